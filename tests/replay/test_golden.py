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


def test_warming_stores_every_template_a_library_replay_needs(tmp_path, monkeypatch):
    from api.golden import warm_templates

    monkeypatch.setenv("UNFASTEN_CACHE_DIR", str(tmp_path))
    first = warm_templates(GOLDEN)
    assert first.traces == len(TRACES) and not first.diverged
    assert first.added and all(n > 0 for n in first.added.values())
    again = warm_templates(GOLDEN)
    assert again.templates == first.templates and all(n == 0 for n in again.added.values())
    # a new process (a fresh replayer on the warmed store) solves nothing cold
    trace, record = read_golden(GOLDEN / "pack16-seed16.json")
    result = DecisionReplayer().replay(trace, record)
    assert result.same
    assert sum(step.solver_calls for step in result.trace.steps) == 0
