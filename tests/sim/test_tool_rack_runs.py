"""The tool rack on the simulator: sound M16/M20 screws and a torqued nut come off by the right tool."""

import dataclasses

import pytest

from api.run_program import run_scenario, skill_models
from planner.trace import FastenerOutcome, Trace
from primitives.robot_executor import RobotExecutor
from sim.pack_generator import PackRecipe, generate_pack
from sim.scenario import load_scenario
from sim.world import build_backend

pytestmark = pytest.mark.slow


def tools_used(trace: Trace, fastener: str) -> list[str]:
    """Return the tools of the fastener's mate steps (the tool each socket path was planned with)."""
    return [s.action.split()[1] for s in trace.steps if s.action and s.action.startswith("(mate ") and
            s.fastener == fastener]


def test_sound_m16_and_m20_screws_end_in_the_bin_with_the_high_torque_runner() -> None:
    result = run_scenario(load_scenario("m16_m20_row"), grounding="geometric")
    trace, truth = result.trace, result.world_truth()
    assert all(f.outcome is FastenerOutcome.REMOVED for f in trace.fasteners), [
        (f.id, f.outcome, f.reason) for f in trace.fasteners
    ]
    assert sorted(truth.in_bin) == ["s1", "s2", "s3"]
    assert tools_used(trace, "s1") == tools_used(trace, "s3") == ["high-torque-runner"]
    assert tools_used(trace, "s2") == ["nut-runner"]
    changes = [s.action for s in trace.steps if s.action and s.action.startswith("(change-tool")]
    assert changes == ["(change-tool nut-runner high-torque-runner)"]
    m20 = [s for s in trace.steps if s.fastener == "s3" and s.action == "(unfasten s3)"]
    peak = float(m20[-1].outcome_reason.split("peak ")[1].split(" N·m")[0]) if m20 else 0.0
    assert peak == pytest.approx(200.0, abs=1.0)  # turned at its 200 N·m breakaway, not 60


def test_a_torqued_m12_nut_comes_off_by_the_deep_socket_path() -> None:
    result = run_scenario(load_scenario("nut_m12_torqued"), grounding="geometric")
    trace, truth = result.trace, result.world_truth()
    (nut,) = trace.fasteners
    assert nut.outcome is FastenerOutcome.REMOVED and truth.in_bin == ("n1",)
    assert tools_used(trace, "n1") == ["deep-socket-runner"]
    assert not [s for s in trace.steps if s.action and s.action.startswith(("(explore", "(grasp"))]


def test_a_re_aim_whose_view_puts_a_big_head_elsewhere_again_aims_at_the_located_pose() -> None:
    # pack 2 of generated family 7 (M16-M24): a cable over part of s1, an M20, biased the mate's
    # single views by 1.4 and 4.4 mm while locate's fused views were 0.9 mm off; three mates that
    # each failed at 3.1 mm handed it over
    big = ("M16", "M20", "M24")
    recipe = dataclasses.replace(PackRecipe(fasteners=(4, 6)), screw_sizes=big, nut_sizes=big)
    backend = build_backend(generate_pack(7, 2, recipe), 0)
    try:
        executor = RobotExecutor(backend, models=skill_models("neural"))
        obs = executor.initial_observation()
        steps = [
            ("locate", ("s1",)), ("locate", ("s1",)),
            ("change-tool", ("nut-runner", "high-torque-runner")), ("mate", ("high-torque-runner", "s1")),
        ]
        for action, args in steps:
            out = executor.execute(action, args, obs)
            assert out.ok, f"{action}: {out.reason}"
            obs = obs.with_readings(*out.readings)
        said = out.reason
        assert "re-aim's view put the head" in said and "aimed at the located pose" in said, said
    finally:
        backend.close()
