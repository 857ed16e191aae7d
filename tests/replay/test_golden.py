"""Every golden trace replays: its decisions (fast, no physics) and, slow-marked, its physics."""

from pathlib import Path

import pytest

from api.golden import GOLDEN_DIR, golden_traces, read_golden
from api.replay import DecisionReplayer, replay_physics
from sim.scenario import library, load_scenario

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / GOLDEN_DIR
TRACES = golden_traces(GOLDEN)
REPLAYER = DecisionReplayer()


def test_every_library_scenario_has_a_golden_trace_and_they_are_small():
    names = {p.name for p in TRACES}
    for name in library():
        scenario = load_scenario(name)
        assert f"{scenario.name}-seed{scenario.seed}.json" in names, f"no golden trace of {name}"
    size = sum(p.stat().st_size for p in GOLDEN.iterdir())
    assert size <= 20 * 2**20, f"golden traces take {size / 2**20:.1f} MB"


@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_golden_trace_replays_to_the_same_decisions(path):
    trace, record = read_golden(path)
    result = REPLAYER.replay(trace, record)
    assert result.same, result.divergence.render() + "\n" + "\n".join(result.changes)


@pytest.mark.slow
@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_golden_trace_replays_with_physics(path):
    trace, record = read_golden(path)
    result = replay_physics(trace, record)
    assert result.same, result.divergence.render() + "\n" + "\n".join(result.changes)
