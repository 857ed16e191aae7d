import pytest
from fake_backend import FakeBackend

from domain.executor import SafetyLimits
from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.cell_config import CellConfig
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
