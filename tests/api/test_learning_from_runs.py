"""Learning from runs: samples from records, their labels, a candidate version, the gate, rollback.

The runs come from the scripted cell (no physics), whose hidden contact state is the truth the
next-event labels are checked against; the synthetic and held-out sets are small jittered copies
of the scripted cell's clean probes, so that a round trains in seconds.
"""

import contextlib
import dataclasses
import hashlib
import io
import json

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from api.cli import app
from api.golden import write_golden
from api.run_header import model_versions
from api.run_program import Cell, run_scenario
from api.training import contact_runs
from api.training.clearance_runs import ClearanceLearner, view_labels
from api.training.clearance_scenes import ClearanceSample
from api.training.contact_data import ContactSample
from api.training.contact_runs import ContactLearner, contacts, label_by_next_events, run_samples
from api.training.decision_changes import ChangeKind, decision_changes
from api.training.learning_round import RoundOptions, learn_from_runs
from api.training.promotion import GoldenComparison, compare_golden, compare_held_out, gate
from api.training.run_records import read_runs, record_files
from domain.errors import RecordError, UnfastenError
from domain.observation import ContactState
from planner.run_record import record_path
from planner.trace import FactBelief, Trace, TraceStep
from predicates.contact.contact_net import NAME, ContactNet, load_contact_net
from predicates.contact.contact_rule import STATES
from predicates.model_card import WEIGHTS_DIR, ModelCard
from predicates.model_versions import ModelVersions
from sim.doubles.scripted_cell import ScriptedCell, clearance_crop, probe_evidence
from sim.scenario import load_scenario

CONTACT_SKILLS = ("insert", "probe", "fumble", "re-insert")


class TruthSpy:
    """The scripted cell, noting its hidden contact state and obstacles after the skills sensing them."""

    def __init__(self, inner: ScriptedCell) -> None:
        self.inner = inner
        self.truth: dict[tuple[int, str], ContactState] = {}
        self.obstructed: dict[tuple[int, str], bool] = {}  # after each locate and push
        self.dispatched = 0

    def action_names(self):
        return self.inner.action_names()

    def initial_observation(self):
        return self.inner.initial_observation()

    def time(self):
        return self.inner.time()

    def execute(self, action, args, observation):
        outcome = self.inner.execute(action, args, observation)
        if action in CONTACT_SKILLS:
            self.truth[(self.dispatched, args[0])] = self.inner.cell.truths[args[0]].contact
        if action in ("locate", "push"):
            obstacle = self.inner.cell.truths[args[-1]].obstacle
            self.obstructed[(self.dispatched, args[-1])] = obstacle is not None
        self.dispatched += 1
        return outcome


def scripted_runs(folder, scenario, seeds):
    spies = []

    @contextlib.contextmanager
    def factory(world, seed, grounding):
        spies.append(TruthSpy(ScriptedCell.random_pack(len(world.fasteners), seed=seed)))
        yield Cell(spies[-1])

    for seed in seeds:
        result = run_scenario(load_scenario(scenario), seed, factory=factory)
        write_golden(result, folder / f"{scenario}-seed{seed}.json")
    return spies


def toy(n: int, seed: int) -> list[ContactSample]:
    """Jittered clean probes of every state, half of them with a force window."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        state = STATES[i % 3]
        e = probe_evidence(state, sure=True)
        e = dataclasses.replace(
            e, rim_offset=e.rim_offset + rng.normal(0, 0.0004),
            turn_angles=tuple(a + rng.normal(0, 0.01) for a in e.turn_angles),
            lateral_rise=tuple(rng.normal(0, 0.3, 4).tolist()),
        )
        if i % 2 == 0:
            e = dataclasses.replace(e, window_fz=tuple((10 + rng.normal(0, 0.3, 8)).tolist()),
                                    window_fx=tuple(rng.normal(0, 0.3, 8).tolist()),
                                    window_fy=tuple(rng.normal(0, 0.3, 8).tolist()))
        skill = "insert" if i % 2 == 0 else "probe"
        out.append(ContactSample(e, state, "M10", 0.0, skill, seed * 10_000 + i // 2))
    return out


TOY = ContactLearner(
    make_synthetic=lambda n, seed, progress: toy(n, seed),
    make_held_out=lambda n, progress: {"nominal": toy(n, 500), "randomised": toy(n, 501)},
)
SMALL = {"samples": 90, "held_out": 45, "epochs": 25}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    root = tmp_path_factory.mktemp("learning")
    spies = scripted_runs(root / "runs", "pack16", range(3))
    scripted_runs(root / "golden", "pack4", (10, 11))
    return root, spies


def shipped_digest():
    return hashlib.sha256((WEIGHTS_DIR / f"{NAME}.pt").read_bytes()).hexdigest()


def test_next_event_labels_agree_with_the_scripted_cells_hidden_state(recorded):
    root, spies = recorded
    labelled = 0
    for run, spy in zip(read_runs([str(root / "runs")]), spies, strict=True):
        for fid, found in contacts(run.record).items():
            label_by_next_events(found)
            for contact in found:
                for item in contact.items:
                    if contact.label is not None:
                        assert contact.label is spy.truth[(item.dispatch, fid)], contact.why
                        labelled += 1
    samples = run_samples(read_runs([str(root / "runs")]))
    assert len(samples.samples) == labelled >= 40
    assert set(samples.labels) == {"success", "part", "lost"}
    assert samples.label_sources == {"next-event": labelled}
    assert all(s.group >= contact_runs.RUN_GROUPS for s in samples.samples)


def test_records_are_found_in_folders_and_beside_traces_and_stores_are_refused(recorded, tmp_path):
    root, _ = recorded
    folder = record_files([str(root / "runs")])
    trace = root / "runs" / "pack16-seed0.json"
    assert len(folder) == 3 and record_files([str(trace), str(record_path(trace))]) == [record_path(trace)]
    with pytest.raises(RecordError, match="not the evidence"):
        record_files(["sqlite:///campaign.db"])
    with pytest.raises(RecordError, match="no run records"):
        record_files([str(tmp_path)])


def test_a_round_stores_a_new_version_with_its_card_and_keeps_the_shipped_one(recorded, tmp_path):
    root, _ = recorded
    before = shipped_digest()
    options = RoundOptions(weights_dir=tmp_path, golden_dir=root / "golden", **SMALL)
    result = learn_from_runs("contact-state", [str(root / "runs")], options, learner=TOY)
    assert result.report.accepted and result.promoted, result.report.render()
    versions = ModelVersions(NAME, tmp_path)
    assert [v.label for v in versions.catalogue().versions] == ["v1", "v2"]
    assert versions.current_label() == "v2" and load_contact_net(tmp_path).version == result.card.version
    card = versions.card("v2")
    assert card.version.startswith("2-") and card.runs is not None and card.runs.parent == "v1"
    assert card.runs.records == 3 and card.runs.synthetic == 90
    assert card.runs.samples == len(result.runs.samples)
    assert "--from-runs" in card.command
    assert (versions.directory("v2") / "promotion.json").exists()
    assert shipped_digest() == before  # the repository's weights were never touched
    assert load_contact_net(versions.directory("v1")).version == ModelCard.read(NAME).version
    assert all(g.summary() for g in result.report.golden) and len(result.report.golden) == 2


def always_clamped() -> bytes:
    """A contact model that says success, sure, whatever it is shown."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(0)
        model = ContactNet()
    last = model.mlp[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.copy_(torch.tensor([30.0, 0.0, 0.0]))
    buffer = io.BytesIO()
    torch.save(model.state_dict(), buffer)
    return buffer.getvalue()


def test_the_gate_refuses_a_bad_candidate_and_says_why(recorded, tmp_path):
    root, _ = recorded
    for name in (f"{NAME}.json", f"{NAME}.pt"):
        (tmp_path / name).write_bytes((WEIGHTS_DIR / name).read_bytes())
    versions = ModelVersions(NAME, tmp_path)
    card = versions.current_card().model_copy(update={"version": "2-bad"})
    bad = versions.add(card, always_clamped(), "v1")
    current, candidate = versions.directory("v1"), versions.directory(bad.label)
    held_out = compare_held_out(TOY, current, candidate, TOY.held_out(45, print))
    records = sorted((root / "golden").glob("*.json"))
    golden = compare_golden(TOY, current, candidate, tmp_path, records, print)
    report = gate(NAME, bad.label, "v1", held_out, golden)
    assert not report.accepted
    text = report.render()
    assert "refused" in text and "accuracy" in text and "confident wrong answers" in " ".join(report.reasons)
    risky = [c for g in report.golden for c in g.risky]
    assert risky and any(c.subject.startswith("(clamped") and c.candidate.startswith("true") for c in risky)
    assert any(c.kind is ChangeKind.ACTION and "(unfasten" in c.candidate for c in risky)
    versions.judge(bad.label, report.accepted, "; ".join(report.reasons), report.to_json())
    assert versions.current_label() == "v1"
    json.dumps(report.to_json())


def test_cli_trains_from_runs_and_rollback_restores_the_previous_version(recorded, tmp_path, monkeypatch):
    root, _ = recorded
    monkeypatch.setattr(contact_runs, "LEARNER", TOY)
    runner = CliRunner()
    args = ["train", "contact-state", "--from-runs", str(root / "runs"), "--out", str(tmp_path),
            "--golden", str(root / "golden"), "--n", "90", "--held-out", "45", "--epochs", "25", "--json"]
    trained = runner.invoke(app, args)
    assert trained.exit_code == 0, trained.output
    body = json.loads(trained.output)
    assert body["status"] == "promoted" and body["version"] == "v2"
    assert body["report"]["verdict"] == "accepted"
    listing = runner.invoke(app, ["models", "list", "--weights-dir", str(tmp_path), "--json"])
    listed = json.loads(listing.output)
    assert listed["models"][0]["promoted"] == "v2" and listed["models"][0]["rollback_targets"] == ["v1"]
    back = runner.invoke(app, ["models", "rollback", "contact-state", "--weights-dir", str(tmp_path)])
    assert back.exit_code == 0 and "v1 promoted again (was v2)" in back.output
    assert hashlib.sha256((tmp_path / f"{NAME}.pt").read_bytes()).hexdigest() == shipped_digest()
    again = runner.invoke(app, ["models", "rollback", "contact-state", "--weights-dir", str(tmp_path)])
    assert again.exit_code == 2 and "promoted before v1" in again.output


def test_cli_says_what_is_wrong_with_the_sources_the_model_and_the_labelling(recorded):
    root, _ = recorded
    runner = CliRunner()
    store = runner.invoke(app, ["train", "contact-state", "--from-runs", "sqlite:///campaign.db"])
    assert store.exit_code == 2 and "store keeps facts" in store.output
    model = runner.invoke(app, ["train", "thread-state", "--from-runs", str(root / "runs")])
    assert model.exit_code == 2 and "learns from runs" in model.output and "contact-state" in model.output
    labels = runner.invoke(app, ["train", "contact-state", "--from-runs", str(root), "--labels", "truth"])
    assert labels.exit_code == 2 and "sim-truth" in labels.output


def test_the_run_header_names_each_models_version_and_weights():
    versions = model_versions()
    card = ModelCard.read(NAME)
    assert versions[NAME]["card"] == card.version
    assert versions[NAME]["weights_sha256"] == shipped_digest()[:16]


def belief(fact, value, confidence, known=True):
    return FactBelief(fact=fact, value=value, confidence=confidence, known=known, source="contact-net v1")


def step(index, state, action):
    return TraceStep(index=index, sim_time=0.0, state=state, plan=[], plan_changed=False, action=action)


def test_decision_changes_tell_confidence_from_belief_and_mark_the_risky_ones():
    current = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.97)], "(fumble s1)")])
    closer = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.91)], "(fumble s1)")])
    [change] = decision_changes("r", current, closer)
    assert change.kind is ChangeKind.CONFIDENCE and not change.risky
    unsure = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.6, known=False)], "(probe s1)")])
    kinds = {c.kind: c for c in decision_changes("r", current, unsure)}
    assert not kinds[ChangeKind.BELIEF].risky and "more sensing" in kinds[ChangeKind.BELIEF].why
    assert not kinds[ChangeKind.ACTION].risky
    clamped = Trace(steps=[step(0, [belief("(clamped s1)", True, 0.99)], "(unfasten s1)")])
    risky = [c for c in decision_changes("r", current, clamped) if c.risky]
    assert {c.subject for c in risky} == {"(clamped s1)", "action"}
    clear = Trace(steps=[step(0, [belief("(target-clear s1)", True, 0.99)], "(fumble s1)")])
    [sure] = [c for c in decision_changes("r", current, clear) if c.subject == "(target-clear s1)"]
    assert sure.risky and "tool goes in" in sure.why



def test_the_gate_says_how_the_promoted_version_re_decides_a_recording_it_does_not_match():
    current = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.97)], "(fumble s1)")])
    closer = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.91)], "(fumble s1)")])
    unsure = Trace(steps=[step(0, [belief("(part-clamped s1)", True, 0.6, known=False)], "(probe s1)")])
    assert GoldenComparison("r").summary() == "r: same decisions"
    drifted = GoldenComparison("r", (), False, recording_drift=tuple(decision_changes("r", current, closer)))
    assert drifted.summary() == (
        "r: same decisions; the promoted version re-decides the recording with other confidences only"
    )
    moved = GoldenComparison("r", (), False, recording_drift=tuple(decision_changes("r", current, unsure)))
    assert moved.summary() == (
        "r: same decisions; the promoted version re-decides the recording with 1 belief, 1 action change(s)"
    )

def test_sim_truth_says_why_a_run_of_a_cell_without_a_simulator_keeps_its_next_event_labels(recorded):
    from api.training.run_learning import Labels

    root, _ = recorded
    samples = run_samples(read_runs([str(root / "runs")]), Labels.SIM_TRUTH)
    assert len(samples.truth_notes) == 3
    assert all("not recorded on a simulator" in n for n in samples.truth_notes)
    assert samples.label_sources == {"next-event": len(samples.samples)} and not samples.agreement


def clear_toy(n: int, seed: int) -> list[ClearanceSample]:
    """The scripted cell's clean head view and its cable view, with a jittered obstruction measure."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        obstructed = i % 2 == 1
        e = clearance_crop(obstructed)
        e = dataclasses.replace(e, obstruction=float(np.clip(e.obstruction + rng.normal(0, 0.03), 0, 1)))
        out.append(ClearanceSample(e, obstructed, 0.42 if obstructed else 0.0))
    return out


def test_target_clear_views_are_clear_when_the_tool_reached_the_head_and_a_round_versions_them(
    recorded, tmp_path
):
    root, spies = recorded
    runs = read_runs([str(root / "runs")])
    labelled = 0
    for run, spy in zip(runs, spies, strict=True):
        for k, fid, _, obstructed, why in view_labels(run.record):
            if obstructed is None:
                assert "push came next" in why or "before the tool reached" in why or "ended" in why
            else:
                assert obstructed is spy.obstructed[(k, fid)] is False, why
                labelled += 1
    assert labelled >= 20
    learner = ClearanceLearner(
        make_synthetic=lambda n, seed, progress: clear_toy(n, seed),
        make_held_out=lambda n, progress: {"nominal": clear_toy(n, 500), "randomised": clear_toy(n, 501)},
    )
    options = RoundOptions(weights_dir=tmp_path, golden_dir=root / "golden", samples=120, held_out=40,
                           epochs=3)
    result = learn_from_runs("target-clear", [str(root / "runs")], options, learner=learner)
    assert result.card.runs is not None and result.card.runs.labels == {"clear": labelled}
    shipped = ModelVersions("target-clear", tmp_path).version("v1")
    assert result.version.label == "v2" and shipped.decision.value == "shipped"
    assert "clear_threshold" in result.card.metrics


@pytest.mark.slow
def test_a_round_on_simulated_runs_labels_by_the_simulators_truth(tmp_path):
    """End to end on the simulator: a recorded run, its truth, the recipe's data, the bench's held-out set."""
    from api.training.run_learning import Labels

    result = run_scenario(load_scenario("m10_single"))
    write_golden(result, tmp_path / "runs" / "m10_single-seed1.json")
    options = RoundOptions(weights_dir=tmp_path / "weights", labels=Labels.SIM_TRUTH, samples=40, held_out=30)
    round_ = learn_from_runs("contact-state", [str(tmp_path / "runs")], options)
    assert round_.runs.label_sources == {"sim-truth": len(round_.runs.samples)} and round_.runs.samples
    assert round_.runs.agreement == {"success → success": len(round_.runs.samples)}
    assert round_.version.label == "v2" and round_.card.runs is not None
    assert len(round_.report.golden) >= 16 and {h.condition for h in round_.report.held_out} == {
        "nominal", "randomised"
    }


def test_a_warm_start_fine_tunes_the_parent_and_is_never_worse_on_validation(recorded, tmp_path):
    root, _ = recorded
    options = RoundOptions(weights_dir=tmp_path, golden_dir=root / "golden", warm_start=True, **SMALL)
    said: list[str] = []
    result = learn_from_runs("contact-state", [str(root / "runs")], options, learner=TOY,
                             progress=said.append)
    assert any(line.startswith("fine-tuning from the parent") for line in said)
    assert result.card.command.endswith("--warm-start") and result.card.runs is not None
    assert result.card.runs.parent == "v1"


def test_fit_from_a_parent_keeps_its_normalisation_and_its_validation_loss_is_the_bar():
    from api.training.contact_state import fit, labels_of
    from predicates.contact.contact_net import batch

    parent = load_contact_net(WEIGHTS_DIR).model
    validation = toy(60, 7)
    tuned = fit(toy(90, 3), validation, seed=0, progress=lambda _: None, epochs=3, parent=parent)
    assert torch.equal(tuned.mean, parent.mean) and torch.equal(tuned.std, parent.std)
    probe, window = batch([s.evidence for s in validation])
    with torch.no_grad():
        loss = [float(torch.nn.functional.cross_entropy(m(probe, window), labels_of(validation)))
                for m in (parent, tuned)]
    assert loss[1] <= loss[0] + 1e-6  # the parent itself is the epoch to beat


def test_a_model_that_cannot_be_fine_tuned_says_so(recorded, tmp_path):
    root, _ = recorded
    options = RoundOptions(weights_dir=tmp_path, golden_dir=root / "golden", warm_start=True, **SMALL)
    with pytest.raises(UnfastenError, match="cannot be fine-tuned"):
        learn_from_runs("target-clear", [str(root / "runs")], options)
