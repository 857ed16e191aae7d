import pytest
from fake_backend import FakeBackend

from domain.errors import ProtectiveStopError
from domain.executor import SafetyLimits
from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.outcome import Outcome, OutcomeStatus
from domain.protective_stop import ProtectiveStop
from domain.robot_backend import ToolName
from primitives.cell_config import CellConfig
from primitives.limit_table import SKILL_LIMITS
from primitives.primitive import Context, Primitive
from primitives.skills.insert import Insert


class Sampler(Primitive):
    name = "sampler"

    def _run(self, ctx: Context) -> Outcome:
        ctx.sample_forces()
        ctx.backend.wait(0.5)
        return Outcome(OutcomeStatus.SUCCEEDED, reason="sampled")


class Pusher(Primitive):
    name = "pusher"

    def _run(self, ctx: Context) -> Outcome:
        ctx.backend.force = (0.0, 0.0, 500.0)  # type: ignore[attr-defined]
        ctx.guard.move(ctx.backend.tool_pose())
        return Outcome(OutcomeStatus.SUCCEEDED)


def observation() -> Observation:
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10")
    return Observation({"s1": reading}, ToolReading(ToolName.NUT_RUNNER))


def test_run_stamps_telemetry_and_sim_seconds() -> None:
    out = Sampler(FakeBackend()).run(("s1",), observation())
    assert out.ok and out.reason == "sampled"
    assert out.sim_seconds == pytest.approx(0.5)
    assert set(out.telemetry.series) >= {"fx", "fy", "fz", "sleeve", "spindle_torque"}


def test_run_refuses_the_wrong_tool() -> None:
    out = Insert(FakeBackend(tool=ToolName.GRIPPER)).run(("s1",), observation())
    assert out.status is OutcomeStatus.FAILED
    assert "nut-runner" in out.reason


def test_run_checks_the_arity() -> None:
    out = Sampler(FakeBackend()).run(("s1", "s2"), observation())
    assert out.status is OutcomeStatus.FAILED


def test_force_above_the_limit_is_a_limit_stop_with_reason() -> None:
    backend = FakeBackend()
    out = Pusher(backend, CellConfig(limits=SafetyLimits(contact_force=80.0))).run(("s1",), observation())
    assert out.status is OutcomeStatus.LIMIT_STOP
    assert "80 N" in out.reason
    assert out.readings and out.readings[0].contact_evidence is None
    assert backend.spindle_cmd[0] == 0.0


class Stopped(Primitive):
    """A skill whose move the controller stops (the fake raises what a cell's monitor would)."""

    name = "explore"
    tool = None

    def _run(self, ctx: Context) -> Outcome:
        stop = ProtectiveStop("contact force", "N", 80.0, 84.0, "explore", "touch", 1.000, 1.001, 2.0,
                              (0.999, 1.000, 1.001), (3.0, 84.0, 12.0))
        raise ProtectiveStopError(stop)


def test_a_skill_arms_its_table_limits_and_labels_its_phases() -> None:
    backend = FakeBackend()
    Pusher(backend).run(("s1",), observation())
    assert backend.armed[0].force == 80.0 and backend.armed[0].skill == "pusher"
    insert = FakeBackend()
    Insert(insert).run(("s1",), observation())
    assert insert.armed[0].skill == "insert"
    assert insert.armed[0].speed == SKILL_LIMITS["insert"].speed


def test_a_protective_stop_is_a_limit_stop_with_its_curve_in_the_telemetry() -> None:
    out = Stopped(FakeBackend()).run(("s1",), observation())
    assert out.status is OutcomeStatus.LIMIT_STOP
    assert "84.0 N above the 80 N limit" in out.reason and "explore (touch)" in out.reason
    series = out.telemetry.series
    assert series["stop_peak"] == (84.0,) and series["stop_limit"] == (80.0,)
    assert series["stop_ms"][0] == pytest.approx(1.0)
    assert series["stop_t"] == (0.999, 1.000, 1.001) and series["stop_value"] == (3.0, 84.0, 12.0)
