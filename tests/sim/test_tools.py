import math

import numpy as np
import pytest

from api.bench.reference_unfastening import along_axis
from domain import frames
from domain.errors import BackendError
from domain.geometry import Pose
from domain.robot_backend import TURN_SPEED, WRIST_SPEED, RobotBackend, ToolName
from sim.backend import PyBulletBackend
from sim.scenario import load_scenario, parse_scenario
from sim.sim_control import SimControl
from sim.thread_model import ThreadState
from sim.world import build_backend

NUT = """\
name: short_nut
tool: {start: gripper}
covers: [{id: top, center: [0.0, 0.0, 0.1]}]
fasteners:
  - {id: n1, kind: nut, size: M8, cover: top, engaged_length_mm: 1.0, breakaway_torque: 0.15,
     running_torque: 0.03}
"""


def test_backend_satisfies_both_protocols(m10: PyBulletBackend) -> None:
    robot: RobotBackend = m10  # also checked by mypy in sim/backend.py
    control: SimControl = m10
    assert isinstance(robot, RobotBackend)
    assert isinstance(control, SimControl)


def test_robot_backend_has_no_simulator_controls() -> None:
    sim_only = {"snapshot", "step", "truth", "state_hash", "segmented_frame", "physics_steps", "close"}
    assert not sim_only & set(dir(RobotBackend))


def test_physics_step_takes_whole_fixed_steps(m10: PyBulletBackend) -> None:
    steps, clock = m10.physics_steps, m10.time()
    m10.step(0.05)
    assert m10.physics_steps - steps == round(0.05 / m10.dt)
    assert m10.time() - clock == pytest.approx(0.05)


def test_a_move_turns_at_the_commanded_turn_speed_and_no_faster_than_the_wrist(m10: PyBulletBackend) -> None:
    here = m10.tool_pose()
    axis = frames.z_axis(here.orientation)
    cases = ((TURN_SPEED, TURN_SPEED), (WRIST_SPEED, WRIST_SPEED), (10 * WRIST_SPEED, WRIST_SPEED))
    for speed, expected in cases:
        start = m10.tool_pose()
        turned = frames.quat_mul(frames.quat_axis_angle(axis, math.pi / 2), start.orientation)
        clock = m10.time()
        m10.move_tool(Pose(start.position, turned), speed=0.05, turn_speed=speed)  # in free space
        assert m10.time() - clock == pytest.approx(math.pi / 2 / expected, abs=2 * m10.dt)


def rotate_release(backend: PyBulletBackend, fastener_id: str, cycles: int) -> None:
    """Tactile paper's grasp, rotate 90°, release, rotate back; rising by the pitch as it turns."""
    height = 0.0068
    for _ in range(cycles):
        nut = backend.truth().fasteners[fastener_id]
        backend.move_tool(along_axis(nut.pose, -0.7 * height), speed=0.05, force_limit=30.0)
        backend.set_gripper(0.0, 20.0)
        backend.wait(0.15)
        pose = backend.tool_pose()
        turned = frames.quat_mul(frames.quat_axis_angle(frames.z_axis(pose.orientation), math.pi / 2),
                                 pose.orientation)
        backend.move_tool(along_axis(Pose(pose.position, turned), 0.00125 / 4), speed=0.01, force_limit=80.0)
        if backend.truth().fasteners[fastener_id].removed:
            return
        backend.set_gripper(0.03, 20.0)
        backend.wait(0.15)
        pose = backend.tool_pose()
        back = frames.quat_mul(frames.quat_axis_angle(frames.z_axis(pose.orientation), -math.pi / 2),
                               pose.orientation)
        backend.move_tool(Pose(pose.position, back), speed=0.05)


def test_gripper_unfastens_a_nut_by_rotate_release_and_deposits_it() -> None:
    backend = build_backend(parse_scenario(NUT))
    assert backend.mounted_tool() is ToolName.GRIPPER
    backend.set_gripper(0.03, 20.0)
    backend.move_tool(along_axis(backend.truth().fasteners["n1"].pose, 0.05), speed=0.2)
    rotate_release(backend, "n1", cycles=8)
    truth = backend.truth()
    assert truth.fasteners["n1"].state is ThreadState.HELD
    assert truth.holding == "n1"
    with pytest.raises(BackendError, match="deposit"):
        backend.change_tool(ToolName.NUT_RUNNER)
    before = backend.time()
    assert backend.deposit()
    assert backend.time() > before
    truth = backend.truth()
    assert truth.holding is None and truth.in_bin == ("n1",)
    assert not backend.deposit()


def test_tool_change_takes_time_and_swaps_sensors(m10: PyBulletBackend) -> None:
    assert m10.mounted_tool() is ToolName.NUT_RUNNER
    start = m10.time()
    m10.change_tool(ToolName.GRIPPER)
    assert m10.mounted_tool() is ToolName.GRIPPER
    assert m10.time() - start == pytest.approx(m10.world.scenario.tool.change_seconds)
    assert m10.sleeve_force() == 0.0
    m10.set_gripper(0.02, 10.0)
    m10.wait(0.3)
    assert m10.gripper().width == pytest.approx(0.02, abs=1e-3)


def test_guarded_move_stops_on_the_cover_and_the_wrist_feels_it(m10: PyBulletBackend) -> None:
    m10.change_tool(ToolName.GRIPPER)
    m10.set_gripper(0.0, 20.0)
    m10.move_tool(Pose((0.08, 0.05, 0.15)), speed=0.2)
    result = m10.move_tool(Pose((0.08, 0.05, 0.05)), speed=0.02, force_limit=15.0)
    assert result.stopped_by_force
    assert result.pose.position[2] == pytest.approx(0.1, abs=0.003)
    assert m10.wrench().force[2] > 5.0  # the cover pushes the tool back (+z of the tool frame)


def test_sleeve_compresses_on_a_head_it_cannot_enter(m10: PyBulletBackend) -> None:
    head = m10.truth().fasteners["s1"].pose
    m10.set_spindle(0.0, 5.0)  # a spindle holding still (a free one would let the ribs turn it in)
    m10.move_tool(along_axis(head, 0.03), speed=0.2)
    # corners at the ribs: turn the tool 15° off the 12-point entry angles
    off = frames.quat_mul(head.orientation, frames.quat_axis_angle((0.0, 0.0, 1.0), math.radians(15)))
    m10.move_tool(Pose(along_axis(head, 0.03).position, off), speed=0.2)
    result = m10.move_tool(Pose(along_axis(head, -0.004).position, off), speed=0.01, force_limit=200.0)
    assert not result.stopped_by_force
    k = m10.world.scenario.tool.sleeve_stiffness
    assert m10.sleeve_force() == pytest.approx(k * 0.004, rel=0.25)


def test_pushing_the_foam_clears_the_fastener() -> None:
    backend = build_backend(load_scenario("foam_over_m10"))
    assert backend.truth().fasteners["s1"].obstacles_over == ("foam1",)
    backend.change_tool(ToolName.GRIPPER)
    backend.set_gripper(0.0, 20.0)
    x, y, z = backend.truth().fasteners["s1"].pose.position
    backend.move_tool(Pose((x - 0.06, y, z + 0.012)), speed=0.2)
    backend.move_tool(Pose((x + 0.06, y, z + 0.012)), speed=0.05, force_limit=60.0)
    backend.wait(0.5)
    assert backend.truth().fasteners["s1"].obstacles_over == ()
    assert backend.truth().obstacles["foam1"].position[0] > x + 0.02


def test_camera_depth_is_metric_with_holes_and_noise(m10: PyBulletBackend) -> None:
    head = m10.truth().fasteners["s1"].pose
    tool = Pose((head.position[0], head.position[1] - 0.075, head.position[2] + 0.12))
    m10.move_tool(tool, speed=0.2)
    frame = m10.segmented_frame(320, 240)
    assert frame.rgb.shape == (240, 320, 3) and frame.depth.shape == (240, 320)
    cam = np.asarray(frame.camera_pose.position)
    assert cam == pytest.approx(np.asarray(m10.camera_pose(m10.tool_pose()).position), abs=1e-6)
    expected = cam[2] - head.position[2]
    centre = frame.depth[118:122, 158:162]
    assert np.median(centre) == pytest.approx(expected, rel=0.03)
    assert frame.segmentation is not None
    assert frame.segmentation[120, 160] == m10.world.fasteners["s1"].body
    valid = frame.depth[frame.depth > 0].astype(np.float64) * 1000
    assert np.abs(valid - np.round(valid)).max() < 1e-3  # 1 mm quantisation
    assert (frame.depth == 0).any()  # edge holes around the head


def test_priors_are_near_the_truth_and_include_missing_fasteners() -> None:
    backend = build_backend(load_scenario("pack16"))
    truth = backend.truth()
    priors = {p.fastener_id: p for p in backend.priors()}
    assert set(priors) == set(truth.fasteners)
    offsets = [np.linalg.norm(np.subtract(p.nominal_pose.position, truth.fasteners[k].pose.position))
               for k, p in priors.items()]
    assert 0.0 < np.mean(offsets) < 0.01
    assert truth.fasteners["v3"].state is ThreadState.MISSING
    again = {p.fastener_id: p for p in build_backend(load_scenario("pack16")).priors()}
    assert again == priors


def test_joint_torques_carry_gravity_and_noise(m10: PyBulletBackend) -> None:
    m10.wait(0.05)
    efforts = m10.joint_torques()
    assert len(efforts) == 6
    assert abs(efforts[2]) < 2.0  # the controller carries the slides' weight (docs/safety.md)
    unguarded = build_backend(load_scenario("m10_single"), guarded=False)
    try:
        unguarded.wait(0.05)
        assert unguarded.joint_torques()[2] > 10.0  # without it the z slide holds the tool up
    finally:
        unguarded.close()


def test_pushing_the_cable_off_the_head() -> None:
    backend = build_backend(load_scenario("cable_over_m10"))
    assert backend.truth().fasteners["s1"].obstacles_over == ("cable1",)
    backend.change_tool(ToolName.GRIPPER)
    backend.set_gripper(0.0, 20.0)
    x, y, z = backend.truth().fasteners["s1"].pose.position
    # sweep along the cable's normal (it lies at 30°) at the height of the cable
    nx, ny = -math.sin(math.radians(30)), math.cos(math.radians(30))
    backend.move_tool(Pose((x - 0.05 * nx, y - 0.05 * ny, z + 0.004)), speed=0.2)
    backend.move_tool(Pose((x + 0.06 * nx, y + 0.06 * ny, z + 0.004)), speed=0.05, force_limit=60.0)
    backend.wait(0.5)
    assert backend.truth().fasteners["s1"].obstacles_over == ()


def test_a_light_side_touch_does_not_break_a_nut_away() -> None:
    backend = build_backend(load_scenario("nut_m8_single"))
    nut = backend.truth().fasteners["n1"].pose
    backend.set_gripper(0.0, 20.0)
    x, y, z = nut.position
    for dx, dy in ((0.03, 0.0), (0.0, 0.03), (-0.02, 0.02)):
        backend.move_tool(Pose((x + dx, y + dy, z + 0.01)), speed=0.2)
        backend.move_tool(Pose((x + dx, y + dy, z - 0.003)), speed=0.03)
        touch = backend.move_tool(Pose((x, y, z - 0.003)), speed=0.01, force_limit=4.0)
        assert touch.stopped_by_force
        backend.move_tool(Pose((x + dx, y + dy, z + 0.01)), speed=0.03, force_limit=1e4)
    assert backend.truth().fasteners["n1"].state is ThreadState.FASTENED


def test_each_nut_runner_of_the_rack_gives_its_rated_torque_and_no_more() -> None:
    backend = build_backend(load_scenario("m16_m20_row"), guarded=False)
    try:
        rack = backend.world.rack
        assert set(rack) == {"nut-runner", "high-torque-runner", "deep-socket-runner"}
        assert set(rack["high-torque-runner"]) == {"M16", "M20"} and rack["deep-socket-runner"] == {}
        backend.set_spindle(1.0, 500.0)
        assert backend.world.runners[backend.truth().socket_size].torque_limit == 60.0
        backend.change_tool(ToolName.HIGH_TORQUE_RUNNER)
        assert backend.mounted_tool() is ToolName.HIGH_TORQUE_RUNNER
        backend.set_spindle(1.0, 500.0)
        assert backend.truth().socket_size == "M16"
        assert rack["high-torque-runner"]["M16"].torque_limit == 500.0
    finally:
        backend.close()


def test_a_deep_socket_takes_the_whole_nut() -> None:
    backend = build_backend(load_scenario("nut_m12_torqued"))
    try:
        deep = backend.world.rack["deep-socket-runner"]["M12"]
        standard = backend.world.runners["M12"]
        assert deep.depth == pytest.approx(deep.size.m - 0.001) and deep.depth > standard.depth
    finally:
        backend.close()
