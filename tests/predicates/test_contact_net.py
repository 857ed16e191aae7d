import dataclasses

import pytest

from domain.observation import ContactState
from predicates.contact.contact_net import (
    CHANNELS,
    NAME,
    PROBE_FEATURES,
    WINDOW,
    load_contact_net,
    probe_features,
    window_tensor,
)
from predicates.contact.contact_rule import decide
from predicates.grounding import contact_classifier
from predicates.model_card import WEIGHTS_DIR, ModelCard
from sim.doubles.scripted_cell import probe_evidence

ACCURACY_FLOOR = 0.98  # on the small fresh set below; the bench's 400-sample sets carry the 99.5 % target


@pytest.fixture(scope="module")
def net():
    return load_contact_net()


def windowed(state: ContactState):
    e = probe_evidence(state, sure=True)
    return dataclasses.replace(e, window_fz=(10.0,) * 8, window_fx=(0.5,) * 8, window_fy=(-0.5,) * 8)


def test_shipped_weights_and_card_belong_together(net):
    card = ModelCard.read(NAME)
    assert net.name == "contact-net"
    assert net.version == card.version and net.temperature == card.temperature
    path = WEIGHTS_DIR / card.weights_file
    assert path.stat().st_size == card.weights_bytes <= 1_000_000
    assert card.classes == [s.value for s in (ContactState.SUCCESS, ContactState.PART, ContactState.LOST)]
    assert card.metrics["accuracy"] >= 0.99


def test_features_have_a_fixed_shape_with_and_without_a_window():
    bare = probe_evidence(ContactState.LOST, sure=True)
    assert probe_features(bare).shape == (PROBE_FEATURES,)
    assert window_tensor(bare).shape == (CHANNELS, WINDOW) and not window_tensor(bare).any()
    assert window_tensor(windowed(ContactState.LOST)).any()


def test_probabilities_cover_the_three_states_and_sum_to_one(net):
    for state in (ContactState.SUCCESS, ContactState.PART, ContactState.LOST):
        for evidence in (probe_evidence(state, sure=True), windowed(state)):
            probs = net.probabilities(evidence)
            assert set(probs) == {ContactState.SUCCESS, ContactState.PART, ContactState.LOST}
            assert abs(sum(probs.values()) - 1.0) < 1e-6
            assert all(0.0 <= p <= 1.0 for p in probs.values())


def test_inference_is_deterministic_across_calls_and_loads(net):
    evidence = windowed(ContactState.PART)
    again = load_contact_net()
    assert net.probabilities(evidence) == net.probabilities(evidence) == again.probabilities(evidence)


def test_the_scripted_cells_sure_probes_are_decided_as_meant(net):
    # its unsure ones are not all unsure to the model (a stalled turn means success to it, whatever
    # the rim says): that is why the geometric rule stays the default grounding for now
    for state in (ContactState.SUCCESS, ContactState.PART, ContactState.LOST):
        probs = net.probabilities(probe_evidence(state, sure=True))
        assert decide(probs) is state and probs[state] >= 0.8


def test_neural_mode_names_the_model_and_its_version():
    classifier = contact_classifier("neural")
    assert classifier.name == "contact-net"
    assert classifier.version == ModelCard.read(NAME).version


@pytest.mark.slow
def test_shipped_model_reaches_its_floor_on_fresh_simulator_probes(net):
    from api.training.contact_data import generate

    samples = generate(150, seed=7070)  # a seed neither training nor the bench uses
    right = sum(decide(net.probabilities(s.evidence)) is s.label for s in samples)
    assert right / len(samples) >= ACCURACY_FLOOR
    assert {s.label for s in samples} == {ContactState.SUCCESS, ContactState.PART, ContactState.LOST}
