import base64
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from domain.evidence import CLEARANCE_CROP, ClearanceEvidence
from domain.observation import FastenerKind, FastenerReading, Observation, ToolReading
from domain.robot_backend import ToolName
from domain.state import Fact
from planner.pack_planner import PackPlanner
from planner.problem_builder import DomainModel
from predicates.clearance.clearance_classifier import CachedClearance
from predicates.clearance.clearance_net import CHANNELS, NAME, SCALARS, features, load_clearance_net
from predicates.clearance.clearance_rule import ClearanceRule
from predicates.grounding import (
    SENSED_BY,
    TESTED_BY,
    TESTED_ON,
    Grounder,
    clearance_classifier,
    contact_classifier,
    grounder,
    groundings,
)
from predicates.model_card import WEIGHTS_DIR, ModelCard
from sim.doubles.scripted_cell import clearance_crop

RULE = ClearanceRule()
RECORDED = Path(__file__).parent / "data" / "gen-0-0012-undecided-crops.json"
ACCURACY_FLOOR = 0.98  # on the fresh set below; the bench's 400-crop sets carry the 99.5 % target
FALSELY_CLEAR_CEILING = 0.01
CLEAR, OBSTRUCTS = Fact("target-clear", ("s1",)), Fact("obstructs", ("o1", "s1"))


@pytest.fixture(scope="module")
def net():
    return load_clearance_net()


def observe(evidence, named=True):
    reading = FastenerReading("s1", FastenerKind.SCREW, "M10", pose_std_mm=0.4).updated(
        clear_prob=0.5, obstacle_probs={"o1": 0.97} if named else {}, clearance_evidence=evidence
    )
    return Observation({"s1": reading}, ToolReading(ToolName.NUT_RUNNER), ("o1",))


def test_rule_falls_linearly_to_the_obstruction_threshold():
    assert RULE.clear_probability(clearance_crop(False)) == pytest.approx(0.98)
    half = dataclasses.replace(clearance_crop(False), obstruction=0.06)
    assert RULE.clear_probability(half) == pytest.approx(0.5)
    assert RULE.clear_probability(clearance_crop(True)) == pytest.approx(0.02)


def test_evidence_is_hashable_and_small():
    evidence = clearance_crop(True)
    assert hash(evidence) == hash(clearance_crop(True))
    assert len(evidence.height) == len(evidence.grey) == CLEARANCE_CROP**2


@pytest.mark.parametrize("mode", ["geometric", "neural"])
def test_crop_grounds_target_clear_and_obstructs(mode):
    ground = grounder(mode)
    blocked = ground(observe(clearance_crop(True)))
    assert not blocked.holds(CLEAR) and blocked.is_known(CLEAR)
    assert blocked.holds(OBSTRUCTS)
    clear = ground(observe(clearance_crop(False)))
    assert clear.holds(CLEAR) and not clear.holds(OBSTRUCTS)
    source = "clearance-rule v1" if mode == "geometric" else f"{NAME} v{ModelCard.read(NAME).version}"
    assert clear.beliefs[CLEAR].source == source


@pytest.mark.parametrize("mode", ["geometric", "neural"])
def test_an_unnamed_obstacle_does_not_obstruct(mode):
    state = grounder(mode)(observe(clearance_crop(True), named=False))
    assert not state.holds(OBSTRUCTS) and not state.holds(CLEAR)


def test_a_reading_without_a_crop_keeps_its_clear_probability():
    state = grounder("neural")(observe(None))
    assert CLEAR in state.unknown_facts()  # clear_prob 0.5
    assert state.holds(OBSTRUCTS) and state.confidence(OBSTRUCTS) == pytest.approx(0.97)


class Unsure:
    name, version, clear_threshold = "unsure", "0", 0.99

    def clear_probability(self, evidence):
        return 0.95


def test_a_clear_answer_below_the_classifier_threshold_abstains():
    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(Unsure())))
    state = ground(observe(clearance_crop(False)))
    assert CLEAR in state.unknown_facts() and state.threshold("target-clear") == 0.99


class FairlySureObstructed(Unsure):
    def clear_probability(self, evidence):
        return 0.1


def test_an_obstructed_answer_needs_only_the_ordinary_threshold():
    """A 0.9-sure "obstructed" is known (the planner pushes); it is not re-sensed until 0.99."""
    ground = Grounder(groundings(contact_classifier("geometric"), CachedClearance(FairlySureObstructed())))
    state = ground(observe(clearance_crop(True)))
    assert state.is_known(CLEAR) and not state.holds(CLEAR)
    assert state.threshold("target-clear", False) == 0.8 < state.threshold("target-clear") == 0.99
    assert state.holds(OBSTRUCTS)
    plan = PackPlanner(DomainModel(), SENSED_BY).plan(state).plan
    assert str(plan[0]) == "(push o1 s1)"  # not (locate s1) again


def recorded_crops():
    """Return (dispatch, reading) of every recorded locate crop of a partly covered head."""
    crops = []
    for crop in json.loads(RECORDED.read_text())["crops"]:
        fields = dict(crop["evidence"])
        fields["height"], fields["grey"] = (base64.b64decode(fields[k]) for k in ("height", "grey"))
        fid = crop["fastener"]
        evidence = ClearanceEvidence(**fields)
        reading = FastenerReading(fid, FastenerKind(crop["kind"]), crop["size"], pose_std_mm=0.3).updated(
            clear_prob=0.5, obstacle_probs={f"obstacle-{fid}": 0.97}, clearance_evidence=evidence
        )
        crops.append((crop["dispatch"], reading))
    return crops


RECORDED_CROPS = recorded_crops()


@pytest.mark.parametrize("reading", [r for _, r in RECORDED_CROPS], ids=[str(d) for d, _ in RECORDED_CROPS])
def test_a_recorded_undecided_crop_is_tested_by_a_push_after_the_second_look(reading):
    """A cable over 13–15 % of the footprint (gen-0-0012 s8 and n1): locate twice, then push, never mate."""
    fid = reading.fastener_id
    obs = Observation({fid: reading}, ToolReading(ToolName.NUT_RUNNER), (f"obstacle-{fid}",))
    state = grounder("neural")(obs)
    clear, obstructs = Fact("target-clear", (fid,)), Fact("obstructs", (f"obstacle-{fid}", fid))
    assert {clear, obstructs} <= state.unknown_facts()
    planner = PackPlanner(DomainModel(), SENSED_BY, tested_by=TESTED_BY, tested_on=TESTED_ON)
    own = [str(a) for a in planner.plan(state).plan if fid in a.args]
    assert own[0] == f"(locate {fid})"
    own = [str(a) for a in planner.plan(state, exhausted={Fact("located", (fid,))}).plan if fid in a.args]
    assert own[0] == f"(push obstacle-{fid} {fid})"


def test_shipped_weights_and_card_belong_together(net):
    card = ModelCard.read(NAME)
    assert net.version == card.version and net.temperature == card.temperature
    assert net.clear_threshold == card.metrics["clear_threshold"] >= 0.8
    path = WEIGHTS_DIR / card.weights_file
    assert path.stat().st_size == card.weights_bytes <= 1_000_000
    assert card.classes == ["clear", "obstructed"]
    assert card.metrics["accuracy"] >= ACCURACY_FLOOR and card.recipe.samples >= 1000


def test_features_have_a_fixed_shape(net):
    image, scalars = features(clearance_crop(True))
    assert image.shape == (CHANNELS, CLEARANCE_CROP, CLEARANCE_CROP) and scalars.shape == (SCALARS,)
    assert np.isfinite(image).all()


def test_inference_is_deterministic_and_cached(net):
    evidence = clearance_crop(True)
    assert net.clear_probability(evidence) == load_clearance_net().clear_probability(evidence)
    cached = clearance_classifier("neural")
    assert cached.clear_probability(evidence) == cached.clear_probability(evidence)


@pytest.mark.slow
def test_model_reaches_its_floor_on_fresh_simulator_crops(net):
    from api.training.clearance_scenes import ClearanceScenes
    from api.training.target_clear import metrics

    # 480 crops: on 240 one crop is 0.4 % of the accuracy, and which crops a set holds moves with
    # every change to what the measurement draws from the scene's random stream
    samples = ClearanceScenes(4242, "randomised").samples(480)
    p = net.clear_probabilities([s.evidence for s in samples])
    scores, _ = metrics(p, [s.obstructed for s in samples], net.clear_threshold)
    assert scores["accuracy"] >= ACCURACY_FLOOR
    assert scores["falsely_clear"] <= FALSELY_CLEAR_CEILING


def test_trainer_and_bench_are_registered_under_the_model_name():
    import importlib

    from api.bench.predicates import PREDICATE_BENCHES
    from api.training.trainer import trainer_for

    trainer = trainer_for("obstructs")
    assert trainer.name == NAME and trainer.predicates == ("target-clear", "obstructs")
    for entry in (trainer.entry, PREDICATE_BENCHES[NAME]):
        module, function = entry.split(":")
        assert callable(getattr(importlib.import_module(module), function))


@pytest.mark.slow
def test_the_data_recipe_is_deterministic_from_its_seed():
    from api.training.clearance_scenes import ClearanceScenes

    first, second = (ClearanceScenes(7, "training").samples(12) for _ in range(2))
    assert first == second
    assert ClearanceScenes(8, "training").samples(12) != first
