"""The gripper path on the simulator: sound hand-tight nuts come off and land in the bin (slow)."""

import pytest

from api.run_program import run_library_scenario, run_scenario
from domain.observation import Observation
from domain.outcome import Outcome
from planner.trace import FastenerOutcome
from primitives.robot_executor import RobotExecutor
from sim.backend import PyBulletBackend
from sim.scenario import parse_scenario
from sim.world import build_backend

pytestmark = pytest.mark.slow

HAND_TIGHT = "engaged_length_mm: 6.0, breakaway_torque: 0.2, running_torque: 0.04"
TOP = "tool: {start: gripper}\ncovers: [{id: top, center: [0.0, 0.0, 0.1], size: [0.3, 0.2]}]\n"
PACKS = {
    "lone M12": TOP + f"fasteners: [{{id: n1, kind: nut, size: M12, cover: top, {HAND_TIGHT}}}]\n",
    "two M8 30 mm apart": TOP + (
        "fasteners:\n"
        f"  - {{id: n1, kind: nut, size: M8, cover: top, at: [-0.015, 0.0], {HAND_TIGHT}}}\n"
        f"  - {{id: n2, kind: nut, size: M8, cover: top, at: [0.015, 0.0], {HAND_TIGHT}}}\n"
    ),
    "M10 on a wall": (
        "tool: {start: gripper}\ntray: {height: 0.096}\n"
        "covers: [{id: side, center: [0.304, 0.0, 0.048], normal: '+x', size: [0.36, 0.08]}]\n"
        f"fasteners: [{{id: n1, kind: nut, size: M10, cover: side, {HAND_TIGHT}}}]\n"
    ),
}


def test_a_left_hand_nut_is_turned_off_left_hand_and_lands_in_the_bin() -> None:
    result = run_library_scenario("nut_m8_left_hand")
    trace, truth = result.trace, result.world_truth()
    (nut,) = trace.fasteners
    assert nut.outcome is FastenerOutcome.REMOVED
    assert truth.in_bin == (nut.id,)
    turns = [s.outcome_reason for s in trace.steps if s.action and s.action.startswith("(unfasten")]
    assert turns and turns[-1].endswith("left-hand")


@pytest.mark.parametrize("pack", sorted(PACKS))
def test_sound_hand_tight_nuts_are_removed(pack: str) -> None:
    scenario = parse_scenario(f"name: nuts\n{PACKS[pack]}", source=pack)
    result = run_scenario(scenario)
    trace, truth = result.trace, result.world_truth()
    assert all(f.outcome is FastenerOutcome.REMOVED for f in trace.fasteners), [
        (f.id, f.outcome, f.reason) for f in trace.fasteners
    ]
    assert sorted(truth.in_bin) == sorted(f.id for f in trace.fasteners)


@pytest.mark.parametrize("size", ["M12", "M20"])
def test_a_lone_nuts_stud_is_no_obstacle(size: str) -> None:
    text = TOP + f"fasteners: [{{id: n1, kind: nut, size: {size}, cover: top, {HAND_TIGHT}}}]\n"
    backend = build_backend(parse_scenario(f"name: lone\n{text}"))
    try:
        executor = RobotExecutor(backend)  # the classical detector and the geometric rule's evidence
        out = executor.execute("locate", ("n1",), executor.initial_observation())
        (reading,) = out.readings
        assert out.ok and out.obstacles == ()
        assert reading.clearance_evidence is not None and reading.clearance_evidence.obstruction < 0.01
        assert reading.clear_prob is not None and reading.clear_prob >= 0.8  # target-clear's threshold
    finally:
        backend.close()


def test_a_nut_in_a_pack_with_an_obstacle_elsewhere_is_turned_off_by_the_fingers() -> None:
    # a filter set on the nut after the gripper was built used to flip the sign of the fingers'
    # friction in the torque the thread reads: the nut never broke away and the fingers slipped
    text = (
        "name: nut_and_foam\ntool: {start: gripper}\n"
        "covers: [{id: top, center: [0.0, 0.0, 0.1], size: [0.56, 0.36]}]\n"
        "fasteners:\n"
        "  - {id: n1, kind: nut, size: M8, cover: top, at: [-0.2, 0.13], engaged_length_mm: 6.0,"
        " breakaway_torque: 0.15, running_torque: 0.03}\n"
        "  - {id: t5, size: M8, cover: top, at: [0.2, -0.1], engaged_length_mm: 10.0}\n"
        "obstacles: [{id: foam1, kind: foam, over: t5, size: [0.05, 0.05, 0.025], mass: 0.02}]\n"
    )
    result = run_scenario(parse_scenario(text, source="nut_and_foam"), 1)
    trace, truth = result.trace, result.world_truth()
    assert all(f.outcome is FastenerOutcome.REMOVED for f in trace.fasteners)
    assert sorted(truth.in_bin) == ["n1", "t5"]
    turns = [s for s in trace.steps if s.action == "(unfasten n1)"]
    assert len(turns) == 1 and "slips" not in turns[0].outcome_reason
    assert not any(s.action and "deep-socket" in s.action for s in trace.steps)


def test_a_small_nut_squeezed_by_the_fingers_stays_on_its_thread() -> None:
    # bullet's gear row let an M5 under the 52 N grip slide 1.7 mm down its stud without turning
    # (a few degrees of gear error growing 1.2× a step) until the fingers closed over its top
    text = TOP + (
        "fasteners: [{id: n1, kind: nut, size: M5, cover: top, at: [-0.01637, 0.007391], yaw_deg: 5.041,"
        " engaged_length_mm: 7.5, breakaway_torque: 0.278, running_torque: 0.0556}]\n"
    )
    backend = build_backend(parse_scenario(f"name: small_nut\n{text}"), 9)
    try:
        executor = RobotExecutor(backend)
        into_the_bin(backend, executor, executor.initial_observation(),
                     ("locate", "explore", "grasp", "unfasten", "deposit"))
    finally:
        backend.close()


def into_the_bin(
    backend: PyBulletBackend, executor: RobotExecutor, obs: Observation, actions: tuple[str, ...]
) -> None:
    """Dispatch ``actions`` on n1 in turn, each succeeding; n1 ends in the bin."""
    for action in actions:
        out = executor.execute(action, ("n1",), obs)
        assert out.ok, f"{action}: {out.reason}"
        obs = obs.with_readings(*out.readings)
    assert backend.truth().in_bin == ("n1",)


LONE_M5 = TOP + f"fasteners: [{{id: n1, kind: nut, size: M5, cover: top, {HAND_TIGHT}}}]\n"


def explored_high(backend: PyBulletBackend, rise: float) -> tuple[RobotExecutor, Observation, Outcome]:
    """Locate the lone M5, believe it ``rise`` (m) higher than located, and explore it from there."""
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    obs = obs.with_readings(*executor.execute("locate", ("n1",), obs).readings)
    located = obs.fasteners["n1"]
    assert located.pose is not None
    x, y, z = located.pose.position
    high = located.updated(pose=type(located.pose)((x, y, z + rise), located.pose.orientation))
    out = executor.execute("explore", ("n1",), obs.with_readings(high))
    return executor, obs.with_readings(*out.readings), out


def test_fingers_that_pass_over_a_small_nut_touch_again_lower_and_the_grasp_follows() -> None:
    """An M5 located 2.7 mm high (its stud's tip in the ring's depth): explore goes 3 mm lower."""
    backend = build_backend(parse_scenario(f"name: small\n{LONE_M5}"))
    try:
        executor, obs, out = explored_high(backend, 0.0027)
        assert out.ok and "touched 3 mm lower than located" in out.reason, out.reason
        grasp = executor.execute("grasp", ("n1",), obs)
        assert grasp.ok, grasp.reason
    finally:
        backend.close()


def test_touches_that_graze_a_small_nuts_top_edge_go_again_lower_and_the_nut_comes_off() -> None:
    """An M5 located 1.9 mm high: the touches 2.5 mm below graze its top edge and read a smaller nut."""
    backend = build_backend(parse_scenario(f"name: small\n{LONE_M5}"))
    try:
        executor, obs, out = explored_high(backend, 0.0015)  # locate puts it 0.4 mm above its top already
        assert out.ok and "the contour at the located depth read an M4's flats" in out.reason, out.reason
        assert "touched 1.5 mm lower than located" in out.reason and "an M5 nut" in out.reason
        into_the_bin(backend, executor, obs, ("grasp", "unfasten", "deposit"))
    finally:
        backend.close()
