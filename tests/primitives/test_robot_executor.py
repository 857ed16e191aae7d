import re
from importlib import resources

import pytest
from fake_backend import FakeBackend

from domain.errors import UnknownNameError
from domain.geometry import Pose
from domain.observation import FastenerKind
from domain.outcome import OutcomeStatus
from domain.robot_backend import FastenerPrior, RobotBackend, ToolName
from primitives.robot_executor import PRIMITIVES, RobotExecutor

PRIORS = (
    FastenerPrior("s1", "screw", "M10", Pose((0.0, 0.0, 0.1))),
    FastenerPrior("n1", "nut", "M8", Pose((0.1, 0.0, 0.1))),
)


def domain_actions() -> set[str]:
    text = (resources.files("domain") / "disassembly.pddl").read_text()
    return set(re.findall(r"\(:action\s+([\w-]+)", text))


def test_registry_matches_the_domain_both_ways() -> None:
    assert set(PRIMITIVES) == domain_actions()
    assert all(cls.name == name for name, cls in PRIMITIVES.items())


def test_fake_backend_satisfies_the_protocol() -> None:
    backend: RobotBackend = FakeBackend()  # mypy tests/primitives checks it statically
    assert isinstance(backend, RobotBackend)


def test_initial_observation_has_the_drawing_and_nothing_located() -> None:
    executor = RobotExecutor(FakeBackend(PRIORS))
    obs = executor.initial_observation()
    assert set(obs.fasteners) == {"s1", "n1"}
    assert obs.fasteners["n1"].kind is FastenerKind.NUT
    assert all(r.pose is None and r.pose_std_mm is None for r in obs.fasteners.values())
    assert obs.tool.mounted is ToolName.NUT_RUNNER and obs.tool.holding is None


def test_unknown_action_suggests_the_close_name() -> None:
    executor = RobotExecutor(FakeBackend(PRIORS))
    with pytest.raises(UnknownNameError, match="re-insert"):
        executor.execute("reinsert", ("s1",), executor.initial_observation())


def test_hand_over_keeps_the_reason_and_reports_the_tool() -> None:
    executor = RobotExecutor(FakeBackend(PRIORS))
    obs = executor.initial_observation()
    obs = obs.with_readings(obs.fasteners["s1"].updated(fault_reason="seized: no rotation"))
    out = executor.execute("hand-over", ("s1",), obs)
    assert out.ok and out.readings[0].handed_over
    assert "seized" in out.reason
    assert out.tool is not None and out.tool.mounted is ToolName.NUT_RUNNER


def test_deposit_without_a_part_is_never_removed() -> None:
    executor = RobotExecutor(FakeBackend(PRIORS))
    out = executor.execute("deposit", ("s1",), executor.initial_observation())
    assert out.status is OutcomeStatus.FAILED
    assert not out.readings[0].in_bin and out.readings[0].fault is not None


def test_change_tool_tracks_the_mounted_tool() -> None:
    backend = FakeBackend(PRIORS)
    executor = RobotExecutor(backend)
    out = executor.execute("change-tool", ("nut-runner", "gripper"), executor.initial_observation())
    assert out.ok and out.tool is not None and out.tool.mounted is ToolName.GRIPPER
    assert out.sim_seconds == pytest.approx(6.0)


def test_a_part_found_in_the_tool_after_a_retract_is_held_and_deposited() -> None:
    """A fastener freed after its skill gave up rides in the socket: the executor believes the sensor."""
    backend = FakeBackend(PRIORS)
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    obs = obs.with_readings(obs.fasteners["s1"].updated(fault_reason="unfasten tried 3 times"))
    executor.committed = "s1"
    backend.holding = True  # the last failed turn freed it; the magnet kept it in the socket
    out = executor.execute("retract", ("s1",), obs)
    assert out.tool is not None and out.tool.holding == "s1" and out.tool.committed_to == "s1"
    freed = {r.fastener_id: r for r in out.readings}["s1"]
    assert freed.fault is None and not freed.fault_reason
    deposited = executor.execute("deposit", ("s1",), obs.with_readings(freed))
    assert deposited.ok and deposited.readings[0].in_bin
    assert deposited.tool is not None and deposited.tool.holding is None


def test_an_empty_tool_is_not_believed_to_hold_anything() -> None:
    backend = FakeBackend(PRIORS)
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    executor.committed = "s1"
    out = executor.execute("retract", ("s1",), obs)
    assert out.tool is not None and out.tool.holding is None and out.tool.committed_to is None
