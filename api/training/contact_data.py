"""Labelled contact evidence from the simulator: the sleeve set down at random offsets around located heads.

Each world is a random screw layout (:func:`api.bench.skill_trials.random_world`, sizes M5–M20 on
a horizontal and a vertical cover) with its force side randomised from the recipe seed: wrist F/T
white noise, a constant F/T bias the skills see in every reading, the sleeve's real stiffness
and preload against the cell's calibrated values. Every screw is located once; then, per
placement, the estimate is moved a random distance off in the plane (a mixture that covers
success, part and lost about equally, dense across the part/lost boundary near one width across
flats), ``insert`` descends and probes (evidence with its force
window), and ``probe`` measures the same contact again (evidence without a window). The label is
the simulator's truth (:func:`api.bench.skill_trials.true_contact`), never what a skill decided.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from api.bench.skill_trials import random_world, true_contact
from domain.evidence import ContactEvidence
from domain.frames import rotation_matrix
from domain.geometry import Pose, Wrench
from domain.iso_hex import hex_size
from domain.observation import ContactState, Observation
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend
from sim.scenario import Scenario
from sim.world import build_world

Progress = Callable[[str], None]
SIZES = ("M5", "M6", "M8", "M10", "M12", "M16", "M20")
PLACEMENTS = 2  # offset placements per located screw (each gives an insert and a probe sample)
CACHE_DIR = Path(__file__).resolve().parents[2] / ".cache" / "contact-state"  # gitignored


@dataclass(frozen=True)
class Randomisation:
    """Ranges the force side of each world is drawn from (uniform unless a std)."""

    force_std: tuple[float, float] = (0.15, 0.9)  # N per axis, wrist F/T white noise (nominal 0.3)
    bias_std: float = 0.5  # N per axis, constant F/T bias of the world
    stiffness: tuple[float, float] = (0.95, 1.05)  # real sleeve stiffness / the cell's 2000 N/m
    preload: tuple[float, float] = (2.5, 3.5)  # N, sleeve preload
    success_share: float = 0.35  # share of placements within 0.3 mm of the located centre
    beyond_share: float = 0.35  # share of placements from 0.9 s to 8 mm past s (the rim beside the head)
    # contacts after a placement's insert and probe that the cell's contact MDP makes from there, the
    # policy taken from the truth: fumble from a part contact, search and re-insert from a lost one.
    # Not in the shipped recipe: a candidate trained with two (docs/learning.md, "Follow-up contacts")
    # called no lost socket clamped in `bench insert`, but lost 3 of 400 held-out randomised probes
    follow_ups: int = 0

    def as_recipe(self) -> dict[str, object]:
        """Return the ranges as JSON-ready values for the model card."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


NOMINAL = Randomisation()
# the bench's harder condition: three times the F/T noise, larger bias, a worse-calibrated sleeve
HARDER = Randomisation(force_std=(0.6, 2.0), bias_std=1.5, stiffness=(0.92, 1.08), preload=(2.0, 4.0))


@dataclass(frozen=True)
class ContactSample:
    """One probe's evidence, the true contact state then, and where it came from."""

    evidence: ContactEvidence
    label: ContactState
    size: str
    offset_mm: float
    skill: str  # what measured it: "insert" (with a force window), "probe" (without), "fumble", "re-insert"
    group: int = 0  # the placement it came from (splits keep a placement's samples together)


class BiasedBackend(PyBulletBackend):
    """The PyBullet backend whose wrist F/T sensor reads with a constant bias (tool frame)."""

    def __init__(self, scenario: Scenario, seed: int, bias: tuple[float, float, float]) -> None:
        super().__init__(build_world(scenario, seed))
        self.bias = bias

    def wrench(self) -> Wrench:
        """Return the filtered, noisy wrist wrench plus the bias."""
        w = super().wrench()
        force = tuple(f + b for f, b in zip(w.force, self.bias, strict=True))
        return Wrench((force[0], force[1], force[2]), w.torque)


def generate(
    n: int, seed: int, randomisation: Randomisation = NOMINAL, progress: Progress = lambda _: None
) -> list[ContactSample]:
    """Return ``n`` labelled samples made from ``seed`` (the same seed gives the same samples)."""
    rng = np.random.default_rng(seed)
    samples: list[ContactSample] = []
    start = time.perf_counter()
    for backend in _worlds(rng, seed, randomisation):
        try:
            for fid in sorted(backend.world.fasteners):
                samples.extend(_screw_samples(backend, fid, rng, randomisation))
                if len(samples) >= n:
                    return samples[:n]
        finally:
            backend.close()
        progress(f"{len(samples)}/{n} samples, {time.perf_counter() - start:.0f} s")
    return samples[:n]


def _worlds(rng: np.random.Generator, seed: int, r: Randomisation) -> Iterator[BiasedBackend]:
    index = 0
    while True:
        scenario = random_world(rng, seed * 1000 + index)
        sizes = [str(rng.choice(SIZES)) for _ in scenario.fasteners]
        fasteners = tuple(
            f.model_copy(update={"size": s}) for f, s in zip(scenario.fasteners, sizes, strict=True)
        )
        noise = scenario.noise.model_copy(update={"force_std": float(rng.uniform(*r.force_std))})
        tool = scenario.tool.model_copy(
            update={
                "sleeve_stiffness": 2000.0 * float(rng.uniform(*r.stiffness)),
                "sleeve_preload": float(rng.uniform(*r.preload)),
            }
        )
        world = scenario.model_copy(update={"fasteners": fasteners, "noise": noise, "tool": tool})
        bias = rng.normal(0.0, r.bias_std, 3)
        yield BiasedBackend(world, world.seed, (float(bias[0]), float(bias[1]), float(bias[2])))
        index += 1


def _screw_samples(
    backend: BiasedBackend, fid: str, rng: np.random.Generator, r: Randomisation
) -> list[ContactSample]:
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    out = executor.execute("locate", (fid,), obs)
    obs = obs.with_readings(*out.readings)
    reading = obs.fasteners[fid]
    if reading.pose is None:
        return []
    stiffness = executor.config.nut_runner.sleeve_stiffness
    samples: list[ContactSample] = []
    for _ in range(PLACEMENTS):
        radius = _offset(rng, reading.size, r)
        placed = _shifted(obs, fid, radius, float(rng.uniform(0.0, 2 * math.pi)))
        group = int(rng.integers(2**31))
        with backend.snapshot():
            steps: list[tuple[str, ...]] = [("insert",), ("probe",)]
            left = r.follow_ups
            while steps:
                found = _contact_after(executor, fid, placed, steps.pop(0))
                if found is None:
                    break
                placed, evidence, skill = found
                label = true_contact(backend, fid, stiffness)
                samples.append(ContactSample(evidence, label, reading.size, radius * 1000, skill, group))
                if not steps and left > 0 and label in FOLLOW_UP:
                    steps, left = [FOLLOW_UP[label]], left - 1
    return samples


FOLLOW_UP = {ContactState.PART: ("fumble",), ContactState.LOST: ("search", "re-insert")}


def _contact_after(
    executor: RobotExecutor, fid: str, obs: Observation, skills: tuple[str, ...]
) -> tuple[Observation, ContactEvidence, str] | None:
    """Run ``skills`` in turn; return the observation, the last one's contact evidence and its name."""
    evidence = None
    for skill in skills:
        result = executor.execute(skill, (fid,), obs)
        if not result.ok or not result.readings:
            return None
        obs = obs.with_readings(*result.readings)
        evidence = result.readings[0].contact_evidence
    return None if evidence is None else (obs, evidence, skills[-1])


def _offset(rng: np.random.Generator, size: str, r: Randomisation) -> float:
    """Return an in-plane offset (m): near the centre, or anywhere out to beyond the socket's rim."""
    draw = rng.random()
    if draw < r.success_share:
        return float(rng.uniform(0.0, 0.0003))
    s = hex_size(size).s
    if draw < r.success_share + r.beyond_share:
        return float(rng.uniform(0.9 * s, s + 0.008))
    return float(rng.uniform(0.0003, 0.9 * s))


def _shifted(obs: Observation, fid: str, radius: float, angle: float) -> Observation:
    reading = obs.fasteners[fid]
    assert reading.pose is not None
    rot = rotation_matrix(reading.pose.orientation)
    shifted = np.asarray(reading.pose.position) + radius * (
        math.cos(angle) * rot[:, 0] + math.sin(angle) * rot[:, 1]
    )
    pose = Pose((float(shifted[0]), float(shifted[1]), float(shifted[2])), reading.pose.orientation)
    return obs.with_readings(reading.updated(pose=pose))


@dataclass(frozen=True)
class DataSet:
    """Generated samples and the wall time their generation took (s; None if not recorded)."""

    samples: list[ContactSample]
    seconds: float | None


def cached(
    n: int, seed: int, randomisation: Randomisation = NOMINAL, progress: Progress = lambda _: None
) -> DataSet:
    """Return :func:`generate`'s samples, read from the gitignored cache when made before."""
    key = json.dumps({"n": n, "seed": seed, "r": randomisation.as_recipe(), "v": 2}, sort_keys=True)
    path = CACHE_DIR / f"{hashlib.sha256(key.encode()).hexdigest()[:16]}.json"
    if path.exists():
        progress(f"cached data set {path.name}")
        stored = json.loads(path.read_text(encoding="utf-8"))
        if isinstance(stored, list):
            stored = {"seconds": None, "samples": stored}
        return DataSet([_sample_from(d) for d in stored["samples"]], stored["seconds"])
    start = time.perf_counter()
    samples = generate(n, seed, randomisation, progress)
    seconds = round(time.perf_counter() - start, 1)
    CACHE_DIR.mkdir(parents=True, exist_ok=True)
    payload = {"seconds": seconds, "samples": [_sample_to(s) for s in samples]}
    path.write_text(json.dumps(payload), encoding="utf-8")
    return DataSet(samples, seconds)


def _sample_to(s: ContactSample) -> dict[str, object]:
    return {"evidence": asdict(s.evidence), "label": s.label.value, "size": s.size,
            "offset_mm": s.offset_mm, "skill": s.skill, "group": s.group}


def _sample_from(d: dict[str, Any]) -> ContactSample:
    fields: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in d["evidence"].items()}
    evidence = ContactEvidence(**fields)
    return ContactSample(evidence, ContactState(d["label"]), str(d["size"]), float(d["offset_mm"]),
                         str(d["skill"]), int(d["group"]))
