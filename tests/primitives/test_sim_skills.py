"""The skills on the PyBullet backend: a few end-to-end checks against ground truth (slow)."""

import math

import numpy as np
import pytest

from api.run_program import run_library_scenario
from domain.frames import rotation_matrix
from planner.trace import FastenerOutcome
from primitives.robot_executor import RobotExecutor
from sim.scenario import load_scenario
from sim.world import build_backend

pytestmark = pytest.mark.slow


def test_locate_is_sub_millimetre_against_truth() -> None:
    backend = build_backend(load_scenario("m10_tilted"))
    try:
        executor = RobotExecutor(backend)
        obs = executor.initial_observation()
        fid = next(iter(obs.fasteners))
        out = executor.execute("locate", (fid,), obs)
        assert out.ok
        reading = out.readings[0]
        assert reading.pose is not None and reading.pose_std_mm is not None and reading.pose_std_mm < 1.0
        truth = backend.truth().fasteners[fid].pose
        rot = rotation_matrix(truth.orientation)
        delta = rot.T @ (np.asarray(reading.pose.position) - np.asarray(truth.position))
        assert math.hypot(delta[0], delta[1]) < 0.0004
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        assert math.acos(min(1.0, float(normal @ rot[:, 2]))) < 0.02
        assert reading.clear_prob is not None and reading.clear_prob > 0.9
        assert "locate" in out.telemetry.images and out.telemetry.images["locate"][:4] == b"\x89PNG"
    finally:
        backend.close()


@pytest.mark.parametrize("size", ["M5", "M6"])
def test_a_small_nut_is_located_at_its_top_face_not_its_stud(size: str) -> None:
    # the stud stands 4 mm proud of the nut: read as the nut's top, explore's touches pass over it
    from api.bench.explore import nut_world

    backend = build_backend(nut_world(size, np.random.default_rng(2), 7))
    try:
        executor = RobotExecutor(backend)
        obs = executor.initial_observation()
        out = executor.execute("locate", ("n1",), obs)
        assert out.ok, out.reason
        reading = out.readings[0]
        assert reading.pose is not None
        truth = backend.truth().fasteners["n1"].pose
        rot = rotation_matrix(truth.orientation)
        delta = rot.T @ (np.asarray(reading.pose.position) - np.asarray(truth.position))
        assert abs(delta[2]) < 0.001 and math.hypot(delta[0], delta[1]) < 0.0004
        normal = rotation_matrix(reading.pose.orientation)[:, 2]
        assert math.acos(min(1.0, float(normal @ rot[:, 2]))) < math.radians(1.0)
        obs = obs.with_readings(*out.readings)
        explored = executor.execute("explore", ("n1",), obs)
        assert explored.ok and f"an {size} nut" in explored.reason, explored.reason
    finally:
        backend.close()


def test_loop_removes_a_loose_screw_and_the_bin_sees_it() -> None:
    result = run_library_scenario("m10_single")
    trace, truth = result.trace, result.world_truth()
    (result,) = trace.fasteners
    assert result.outcome is FastenerOutcome.REMOVED
    assert truth.in_bin == (result.id,)
    assert any(s.action and s.action.startswith("(unfasten") for s in trace.steps)


@pytest.mark.parametrize(("scenario", "fault"), [("m10_seized", "seized"), ("m10_stripped", "stripped")])
def test_faulty_screws_are_handed_over_with_the_reason(scenario: str, fault: str) -> None:
    result = run_library_scenario(scenario)
    trace, truth = result.trace, result.world_truth()
    (result,) = trace.fasteners
    assert result.outcome is FastenerOutcome.HANDED_OVER
    assert result.reason.startswith(fault)
    assert truth.in_bin == ()
