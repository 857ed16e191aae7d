"""locate, mate and insert in the simulator with the learned fastener detector in the skill models."""

import dataclasses
import math

import numpy as np
import pytest

from domain.frames import rotation_matrix
from predicates.detector.neural_detector import NeuralDetector, load_fastener_detector
from primitives.cell_config import CellConfig
from primitives.robot_executor import RobotExecutor
from primitives.skill_models import SkillModels
from sim.scenario import load_scenario
from sim.world import build_backend

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("scenario", ["m10_tilted", "nut_m8_single", "m10_vertical"])
def test_locate_with_the_neural_detector_finds_the_head(scenario: str) -> None:
    backend = build_backend(load_scenario(scenario))
    try:
        detector = load_fastener_detector()
        executor = RobotExecutor(backend, models=SkillModels(detector=detector))
        obs = executor.initial_observation()
        fid = next(iter(obs.fasteners))
        out = executor.execute("locate", (fid,), obs)
        assert out.ok, out.reason
        reading = out.readings[0]
        assert reading.pose is not None
        truth = backend.truth().fasteners[fid].pose
        rot = rotation_matrix(truth.orientation)
        delta = rot.T @ (np.asarray(reading.pose.position) - np.asarray(truth.position))
        assert math.hypot(delta[0], delta[1]) < 0.0006
        assert isinstance(executor.models.detector, NeuralDetector)
    finally:
        backend.close()


def test_detector_only_locate_is_good_enough_to_insert() -> None:
    backend = build_backend(load_scenario("m10_single"))
    try:
        base = CellConfig()
        config = dataclasses.replace(
            base, locate=dataclasses.replace(base.locate, use_kalman=False, use_ransac=False)
        )
        executor = RobotExecutor(backend, config, models=SkillModels(detector=load_fastener_detector()))
        obs = executor.initial_observation()
        fid = next(iter(obs.fasteners))
        for action in ("locate", "mate", "insert"):
            out = executor.execute(action, (fid,), obs)
            assert out.ok, f"{action}: {out.reason}"
            obs = obs.with_readings(*out.readings)
        assert backend.socket_coupled(fid)
    finally:
        backend.close()


LOCATE_CONFIGS = ("detector only", "detector + Kalman", "detector + RANSAC", "detector + Kalman + RANSAC")


@pytest.mark.bench
def test_bench_locate_runs_both_detectors_side_by_side() -> None:
    import json

    from typer.testing import CliRunner

    from api.cli import app

    args = ["bench", "locate", "--n", "1", "--grounding", "geometric,neural", "--json"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout.strip().splitlines()[-1])
    cases = {r["case"] for r in report["rows"]}
    assert cases == {f"{c} · {m}" for c in LOCATE_CONFIGS for m in ("geometric", "neural")}
    found = [r["value"] for r in report["rows"] if r["metric"] == "found"]
    assert found == [1.0] * 8


def test_a_look_that_sees_no_head_keeps_the_pose_an_earlier_look_put_surely() -> None:
    from domain.observation import Fault

    backend = build_backend(load_scenario("m10_missing"))  # the drawing's screw is not there
    try:
        executor = RobotExecutor(backend)
        obs = executor.initial_observation()
        fid = next(iter(obs.fasteners))
        missing = executor.execute("locate", (fid,), obs)
        assert not missing.ok and missing.readings[0].fault is Fault.UNREACHABLE
        prior = next(p for p in backend.priors() if p.fastener_id == fid)
        seen = obs.fasteners[fid].updated(pose=prior.nominal_pose, pose_std_mm=0.3)  # as an earlier look
        kept = executor.execute("locate", (fid,), obs.with_readings(seen))
        assert kept.ok and "the earlier pose kept" in kept.reason, kept.reason
        reading = kept.readings[0]
        assert reading.fault is None and reading.pose == prior.nominal_pose and reading.pose_std_mm == 0.3
    finally:
        backend.close()
