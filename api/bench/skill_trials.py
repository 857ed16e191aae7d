"""Trials behind ``unfasten bench locate`` and ``bench insert``: random screws, skills, ground truth.

Worlds are generated scenarios (random ISO sizes, positions, small tilts and loose
travel, on a horizontal and a vertical cover). Each trial runs inside
``backend.snapshot()`` so that configurations and detectors see the same world; truth comes from
``backend.truth()`` and ``backend.socket_coupled()``, never from what the skills sensed.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from domain.detection import ScrewDetector
from domain.evidence import ContactEvidence
from domain.frames import rotation_matrix, yaw_in_frame
from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.observation import ContactState, Observation
from predicates.contact.contact_classifier import ContactClassifier
from predicates.contact.contact_rule import decide
from predicates.cross_validation import TurnRule, turn_checked
from predicates.grounding import DEFAULT_MODE, contact_classifier, turn_check
from primitives.cell_config import CellConfig
from primitives.perception.detector import ClassicalDetector
from primitives.perception.hex_pose import wrap_periodic
from primitives.robot_executor import RobotExecutor
from primitives.skill_models import SkillModels
from sim.backend import PyBulletBackend
from sim.scenario import Cover, FastenerSpec, Scenario
from sim.world import build_backend

SIZES = ("M5", "M6", "M8", "M10", "M12")
PER_WORLD = 10
LOCATE_CONFIGS: dict[str, tuple[bool, bool]] = {
    "detector only": (False, False),
    "detector + Kalman": (True, False),
    "detector + RANSAC": (False, True),
    "detector + Kalman + RANSAC": (True, True),
}
MAX_ACTIONS = 20  # the MDP keeps trying until clamped (paper), within a budget


@dataclass(frozen=True)
class LocateTrial:
    """One screw located with one configuration, and whether the insertion after it clamped."""

    config: str
    found: bool
    error_mm: tuple[float, float, float]  # in the fastener frame: in-plane x, y, and along the axis z
    normal_error: float
    yaw_error: float
    views: int
    wall: float
    inserted: bool
    detector: str = "geometric"  # whose detector locate and mate used (the grounding mode's)


@dataclass(frozen=True)
class InsertTrial:
    """One insertion from an offset estimate through the contact MDP."""

    offset_mm: float
    succeeded: bool
    reinserts: int
    actions: int
    decisions: tuple[tuple[ContactState, ContactState], ...]  # (ground truth, predicted)
    sim_seconds: float
    wall: float
    evidence: tuple[ContactEvidence, ...] = ()  # what the probe measured at each decision
    trial: int = 0  # its place in the bench (0-based): the same seed makes the same trial
    fastener: str = ""  # the screw's id and size in its world, e.g. "r5 M12"
    path: tuple[str, ...] = ()  # the actions taken, in order

    def path_text(self) -> str:
        """Return the actions run-length coded: ``insert fumble×3 search re-insert``."""
        runs = [(action, len(list(same))) for action, same in itertools.groupby(self.path)]
        return " ".join(f"{a}×{k}" if k > 1 else a for a, k in runs)


def random_world(rng: np.random.Generator, index: int) -> Scenario:
    """Return a scenario of PER_WORLD random screws: eight on the top cover, two on a side cover."""
    top = Cover(id="top", center=(0.0, 0.0, 0.1), size=(0.5, 0.34))
    side = Cover(id="side", center=(0.3, 0.0, 0.05), normal="+x", size=(0.3, 0.08))
    fasteners = []
    for k in range(PER_WORLD):
        on_side = k >= 8
        if on_side:
            at = (-0.08 + 0.16 * (k - 8) + rng.uniform(-0.01, 0.01), rng.uniform(-0.005, 0.005))
        else:
            at = (
                -0.18 + 0.12 * (k % 4) + rng.uniform(-0.01, 0.01),
                -0.09 + 0.18 * (k // 4) + rng.uniform(-0.01, 0.01),
            )
        tilt = tuple(float(np.clip(rng.normal(0.0, 1.0), -2.5, 2.5)) for _ in range(2))
        fasteners.append(
            FastenerSpec(
                id=f"r{k}",
                size=str(rng.choice(SIZES)),
                cover="side" if on_side else "top",
                at=at,
                tilt_deg=(tilt[0], tilt[1]),
                initial_travel_mm=float(rng.uniform(0.0, 2.0)),
            )
        )
    return Scenario(name=f"random-screws-{index}", seed=index, covers=(top, side), fasteners=tuple(fasteners))


def worlds(n: int, seed: int) -> Iterator[tuple[PyBulletBackend, list[str]]]:
    """Yield backends with their screw ids until ``n`` screws have been handed out."""
    rng = np.random.default_rng(seed)
    handed, index = 0, 0
    while handed < n:
        scenario = random_world(rng, seed * 1000 + index)
        backend = build_backend(scenario, scenario.seed)
        ids = [f.id for f in scenario.fasteners][: n - handed]
        try:
            yield backend, ids
        finally:
            backend.close()
        handed += len(ids)
        index += 1


def true_contact(backend: PyBulletBackend, fid: str, stiffness: float) -> ContactState:
    """Return the ground-truth contact state of the sleeve on screw ``fid``."""
    if backend.socket_coupled(fid):
        return ContactState.SUCCESS
    truth = backend.truth()
    head = truth.fasteners[fid]
    rot = rotation_matrix(head.pose.orientation)
    tool = truth.tool_pose
    axis = rotation_matrix(tool.orientation)[:, 2]
    rim = np.asarray(tool.position) + backend.sleeve_force() / stiffness * axis
    offset = float((rim - np.asarray(head.pose.position)) @ rot[:, 2])
    if backend.sleeve_force() < 1.0:
        return ContactState.LOST
    return ContactState.PART if offset > -0.5 * hex_size(head.size).k else ContactState.LOST


def _frame_error(estimate: Pose, truth: Pose) -> tuple[tuple[float, float, float], float, float]:
    """Return the position error in the true fastener frame (mm), the normal and the yaw error (rad)."""
    rot = rotation_matrix(truth.orientation)
    delta = rot.T @ (np.asarray(estimate.position) - np.asarray(truth.position)) * 1000
    n_est, n_true = rotation_matrix(estimate.orientation)[:, 2], rot[:, 2]
    normal_error = math.acos(max(-1.0, min(1.0, float(n_est @ n_true))))
    side_true = wrap_periodic(yaw_in_frame(rot[:, 0], n_true) + math.pi / 2)
    side_est = yaw_in_frame(rotation_matrix(estimate.orientation)[:, 0], n_est)
    yaw_error = abs(wrap_periodic(side_est - side_true))
    return (float(delta[0]), float(delta[1]), float(delta[2])), normal_error, yaw_error


def locate_trials(
    n: int, seed: int, detectors: Mapping[str, ScrewDetector] | None = None
) -> list[LocateTrial]:
    """Locate ``n`` random screws with every configuration and detector; insert after each (Table I).

    ``detectors`` maps a name (the grounding mode whose detector it is) to the detector locate
    and mate use; by default the classical one alone, as ``geometric``.
    """
    chosen = dict(detectors) if detectors else {"geometric": ClassicalDetector()}
    trials: list[LocateTrial] = []
    for backend, ids in worlds(n, seed):
        for fid in ids:
            for detector_name, detector in chosen.items():
                for name, (kalman, ransac) in LOCATE_CONFIGS.items():
                    with backend.snapshot():
                        trial = _locate_once(backend, fid, name, kalman, ransac, detector)
                    trials.append(dataclasses.replace(trial, detector=detector_name))
    return trials


def _locate_once(
    backend: PyBulletBackend, fid: str, name: str, kalman: bool, ransac: bool, detector: ScrewDetector
) -> LocateTrial:
    base = CellConfig()
    config = dataclasses.replace(
        base, locate=dataclasses.replace(base.locate, use_kalman=kalman, use_ransac=ransac)
    )
    executor = RobotExecutor(backend, config, models=SkillModels(detector=detector))
    obs = executor.initial_observation()
    start = time.perf_counter()
    outcome = executor.execute("locate", (fid,), obs)
    wall = time.perf_counter() - start
    obs = obs.with_readings(*outcome.readings)
    reading = obs.fasteners[fid]
    views = len(outcome.telemetry.series.get("view_x", ()))
    if reading.pose is None or not outcome.ok:
        nan = (math.nan, math.nan, math.nan)
        return LocateTrial(name, False, nan, math.nan, math.nan, views, wall, False)
    error, normal_error, yaw_error = _frame_error(reading.pose, backend.truth().fasteners[fid].pose)
    inserted = False
    for action in ("mate", "insert"):
        out = executor.execute(action, (fid,), obs)
        obs = obs.with_readings(*out.readings)
        if not out.ok:
            break
    else:
        inserted = backend.socket_coupled(fid)
    return LocateTrial(name, True, error, normal_error, yaw_error, views, wall, inserted)


#: the turn test as the default mode's grounding reads it (docs/cross-validation.md)
CROSS_CHECK = turn_check(DEFAULT_MODE)


def insert_trials(
    n: int, seed: int, contact: ContactClassifier | None = None, turn: TurnRule | None = CROSS_CHECK
) -> list[InsertTrial]:
    """Run ``n`` insertions from estimates 2.5–9.5 mm off through the contact MDP (§IV.C).

    ``contact`` decides each contact state (default: the grounding of the default mode), checked
    against the probe's turn test as the cross-validating grounding does (``turn`` None: the
    model alone, as the solo modes ground it).
    """
    classifier = contact or contact_classifier(DEFAULT_MODE)
    rng = np.random.default_rng(seed + 7)
    trials: list[InsertTrial] = []
    for backend, ids in worlds(n, seed):
        for fid in ids:
            with backend.snapshot():
                trial = _insert_once(backend, fid, rng, classifier, turn)
            size = backend.world.scenario.fastener(fid).size
            trials.append(dataclasses.replace(trial, trial=len(trials), fastener=f"{fid} {size}"))
    return trials


def _offset_observation(
    executor: RobotExecutor, fid: str, rng: np.random.Generator
) -> tuple[Observation, float]:
    """Locate ``fid`` properly, then move its estimate 2.5–9.5 mm off in a random in-plane direction."""
    obs = executor.initial_observation()
    obs = obs.with_readings(*executor.execute("locate", (fid,), obs).readings)
    reading = obs.fasteners[fid]
    assert reading.pose is not None
    rot = rotation_matrix(reading.pose.orientation)
    radius, angle = rng.uniform(0.0025, 0.0095), rng.uniform(0.0, 2 * math.pi)
    shifted = np.asarray(reading.pose.position) + radius * (
        math.cos(angle) * rot[:, 0] + math.sin(angle) * rot[:, 1]
    )
    pose = Pose((float(shifted[0]), float(shifted[1]), float(shifted[2])), reading.pose.orientation)
    return obs.with_readings(reading.updated(pose=pose)), radius * 1000


def _insert_once(
    backend: PyBulletBackend, fid: str, rng: np.random.Generator, contact: ContactClassifier,
    turn: TurnRule | None,
) -> InsertTrial:
    executor = RobotExecutor(backend)
    stiffness = executor.config.nut_runner.sleeve_stiffness
    obs, offset = _offset_observation(executor, fid, rng)
    sim0, start = backend.time(), time.perf_counter()
    decisions: list[tuple[ContactState, ContactState]] = []
    measured: list[ContactEvidence] = []
    reinserts = actions = 0
    action = "insert"
    path: list[str] = []
    while actions < MAX_ACTIONS:
        path.append(action)
        out = executor.execute(action, (fid,), obs)
        obs = obs.with_readings(*out.readings)
        actions += 1
        reinserts += action == "re-insert"
        evidence = obs.fasteners[fid].contact_evidence
        if not out.ok and action != "search":
            action = "insert"  # a limit stop backed the sleeve off: start again from the estimate
            continue
        if action == "search":
            action = "re-insert" if out.ok else "insert"
            continue
        if evidence is None:
            action = "insert"
            continue
        predicted = decide(turn_checked(contact.probabilities(evidence), evidence, turn))
        decisions.append((true_contact(backend, fid, stiffness), predicted))
        measured.append(evidence)
        if predicted is ContactState.SUCCESS:
            break
        action = "fumble" if predicted is ContactState.PART else "search"
    succeeded = backend.socket_coupled(fid)
    return InsertTrial(
        offset,
        succeeded,
        reinserts,
        actions,
        tuple(decisions),
        backend.time() - sim0,
        time.perf_counter() - start,
        tuple(measured),
        path=tuple(path),
    )
