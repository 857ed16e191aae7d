import math

import pytest

from api.bench.reference_unfastening import RPM_120, seat, unfasten
from domain.geometry import Pose
from sim.backend import PyBulletBackend
from sim.scenario import load_scenario, parse_scenario
from sim.thread_model import PRISMATIC, REVOLUTE, ThreadState
from sim.world import build_backend


def test_m10_comes_free_after_engaged_length_over_pitch_turns(m10: PyBulletBackend) -> None:
    seat(m10, "s1")
    assert m10.spindle().velocity == 0.0  # stalled on the held head
    turns = unfasten(m10, "s1")
    truth = m10.truth().fasteners["s1"]
    assert truth.state is ThreadState.HELD
    assert m10.truth().holding == "s1"
    expected = truth.engaged_length_mm / 1.5
    assert abs(turns - expected) / expected < 0.05


def test_seized_screw_stalls_at_the_torque_limit_without_travel() -> None:
    backend = build_backend(load_scenario("m10_seized"))
    seat(backend, "s1")
    backend.set_spindle(RPM_120, 40.0)
    before = backend.spindle().angle
    backend.wait(1.0)
    state = backend.spindle()
    truth = backend.truth().fasteners["s1"]
    assert truth.state is ThreadState.FASTENED
    assert abs(truth.travel_mm) < 0.05
    assert abs(state.torque - 40.0) < 1.0
    assert abs(state.angle - before) < math.radians(2)


def test_stripped_screw_turns_without_travel() -> None:
    backend = build_backend(load_scenario("m10_stripped"))
    seat(backend, "s1")
    backend.set_spindle(RPM_120, 60.0)
    before = backend.spindle().angle
    backend.wait(1.5)
    truth = backend.truth().fasteners["s1"]
    assert truth.state is ThreadState.TURNING
    assert (backend.spindle().angle - before) / (2 * math.pi) > 2.0
    assert abs(truth.travel_mm) < 0.05


def test_cross_threaded_screw_runs_with_high_torque() -> None:
    backend = build_backend(load_scenario("m10_cross_threaded"))
    seat(backend, "s1")
    backend.set_spindle(RPM_120, 60.0)
    backend.wait(1.0)
    assert backend.truth().fasteners["s1"].state is ThreadState.TURNING
    assert backend.spindle().torque > 10.0


@pytest.mark.parametrize("name", ["m10_vertical", "m10_tilted", "m10_left_hand", "m10_arm"])
def test_screws_off_axis_and_left_hand_come_free(name: str) -> None:
    backend = build_backend(load_scenario(name))
    seat(backend, "s1")
    hand = backend.world.scenario.fastener("s1").hand
    if hand == "left":
        backend.set_spindle(-1.0, 2.0)
    turns = unfasten(backend, "s1", velocity_sign=-1.0 if hand == "left" else 1.0)
    assert backend.truth().fasteners["s1"].state is ThreadState.HELD
    assert abs(abs(turns) - 8.0) < 0.4


def test_a_carried_screw_does_not_push_on_the_socket(m10: PyBulletBackend) -> None:
    seat(m10, "s1")
    unfasten(m10, "s1")
    assert m10.truth().holding == "s1"
    pose = m10.tool_pose()
    x, y, z = pose.position
    result = m10.move_tool(Pose((x + 0.05, y, z + 0.05), pose.orientation), speed=0.05, force_limit=5.0)
    assert not result.stopped_by_force
    assert max(abs(f) for f in m10.wrench().force) < 2.0


def _displaced_nut(spec: str, turn: float, slide: float) -> tuple[float, float, float]:
    """Break a nut away, turn it by ``turn`` and slide it by ``slide`` off its thread; follow the thread.

    Return its travel at breakaway, its travel after ``follow_thread`` and its pitch (m).
    """
    text = (
        "name: nut\ntool: {start: gripper}\ncovers: [{id: top, center: [0.0, 0.0, 0.1], size: [0.3, 0.2]}]\n"
        f"fasteners: [{{id: n1, kind: nut, cover: top, engaged_length_mm: 7.0, {spec}}}]\n"
    )
    backend = build_backend(parse_scenario(text))
    try:
        nut = backend.world.fasteners["n1"]
        travel0, angle0 = nut.mem.hold
        nut.mem.state = ThreadState.TURNING
        nut.apply_memory()
        backend.world.client.resetJointState(nut.body, REVOLUTE, angle0 + turn, 0.0)
        backend.world.client.resetJointState(nut.body, PRISMATIC, travel0 + slide, 0.0)
        nut.follow_thread()
        return travel0, nut.travel(), nut.pitch
    finally:
        backend.close()


def test_a_turning_nut_that_slid_along_its_stud_is_put_back_on_its_thread_law() -> None:
    # half a turn out, but 1.7 mm down its stud (what the fingers' squeeze did to an M5)
    before, after, pitch = _displaced_nut("size: M5", math.pi, -0.0017)
    assert after == pytest.approx(before + pitch / 2, abs=1e-9)


def test_a_stripped_nut_that_turns_stays_where_it_broke_away() -> None:
    before, after, _ = _displaced_nut("size: M6, fault: stripped", 3 * math.pi, 0.0005)  # dragged up
    assert after == pytest.approx(before, abs=1e-9)
