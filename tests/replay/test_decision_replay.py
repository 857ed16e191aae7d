import gzip
import json

import pytest
from typer.testing import CliRunner

from api.cli import app
from api.replay import DecisionReplayer, replay_decisions
from api.run_program import run_scenario, scripted_cell
from api.trace_summary import write_trace
from domain.errors import RecordError
from planner.run_record import RunRecord, record_path
from predicates.grounding import grounder
from sim.scenario import load_scenario


@pytest.fixture(scope="module")
def recorded():
    """A scripted pack4 run on the default groundings: trace and record (no physics)."""
    return run_scenario(load_scenario("pack4"), factory=scripted_cell)


@pytest.fixture()
def written(recorded, tmp_path):
    path = tmp_path / "pack4.json"
    write_trace(recorded.trace, path)
    recorded.record.write(record_path(path))
    return path


def test_a_record_replays_to_the_same_decisions(recorded, tmp_path):
    path = recorded.record.write(tmp_path / "r.record.jsonl.gz")
    result = replay_decisions(recorded.trace, RunRecord.read(path))
    assert result.same and result.changes == []
    assert [s.action for s in result.trace.steps] == [s.action for s in recorded.trace.steps]
    assert recorded.record.header["grounding"] == "neural" and recorded.record.header["models"]


def test_records_are_byte_for_byte_deterministic(recorded, tmp_path):
    again = run_scenario(load_scenario("pack4"), factory=scripted_cell)
    a = recorded.record.write(tmp_path / "a.record.jsonl.gz").read_bytes()
    assert again.record.write(tmp_path / "b.record.jsonl.gz").read_bytes() == a


def test_a_changed_threshold_is_a_divergence_that_names_the_fact_and_the_threshold(recorded):
    strict = grounder("neural")
    strict.thresholds = dict(strict.thresholds, clamped=0.999999)
    result = replay_decisions(recorded.trace, recorded.record, grounder=strict)
    assert not result.same
    text = result.divergence.render()
    assert "first divergence at step" in text and "(clamped s" in text
    assert "threshold of clamped 0.8 → 0.999999" in text
    assert "threshold of clamped: 0.8 recorded, 0.999999 now" in result.changes


def test_other_groundings_diverge_and_say_which_grounding_decided(recorded):
    result = replay_decisions(recorded.trace, recorded.record, grounding="geometric")
    assert not result.same
    text = result.divergence.render()
    assert "contact-net" in text or "target-clear v" in text  # the recorded model
    assert "contact-rule v1" in text or "clearance-rule v1" in text  # the rule that replaced it


def test_replaying_many_runs_in_one_process_reuses_solved_templates(recorded):
    replayer = DecisionReplayer()
    first = replayer.replay(recorded.trace, recorded.record)
    second = replayer.replay(recorded.trace, recorded.record)
    assert first.same and second.same
    assert sum(s.solver_calls for s in second.trace.steps) == 0


def test_cli_exits_0_when_same_and_1_with_the_divergence(written):
    runner = CliRunner()
    same = runner.invoke(app, ["replay", str(written)])
    assert same.exit_code == 0, same.output
    assert "same decisions" in same.output
    changed = runner.invoke(app, ["replay", str(written), "--grounding", "geometric", "--json"])
    assert changed.exit_code == 1
    body = json.loads(changed.output)
    assert body["status"] == "diverged" and "first divergence at step" in body["divergence"]


def test_cli_says_what_is_wrong_with_a_missing_or_broken_record(written):
    runner = CliRunner()
    record = record_path(written)
    record.write_bytes(gzip.compress(b'{"version": 1, "header": {}}\n{"initial": {"$type": "Nope"}}\n'))
    broken = runner.invoke(app, ["replay", str(written)])
    assert broken.exit_code == 2 and "unreadable entry" in broken.output
    record.write_bytes(b"not gzip")
    assert "not a gzip-compressed run record" in runner.invoke(app, ["replay", str(written)]).output
    record.unlink()
    missing = runner.invoke(app, ["replay", str(written)])
    assert missing.exit_code == 2 and "no run record" in missing.output
    assert runner.invoke(app, ["replay", str(written.with_name("nope.json"))]).exit_code == 2


def test_a_truncated_record_names_the_line(recorded, tmp_path):
    path = recorded.record.write(tmp_path / "t.record.jsonl.gz")
    text = gzip.decompress(path.read_bytes()).decode()
    path.write_bytes(gzip.compress(text[: len(text) // 2].encode()))
    with pytest.raises(RecordError, match=r"t\.record\.jsonl\.gz:\d+: "):
        RunRecord.read(path)
