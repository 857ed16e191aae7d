"""The geometric contact rule: thresholds on the probe evidence, naive Bayes over the states."""

import math

import pytest

from domain.evidence import ContactEvidence
from domain.observation import ContactState
from predicates.contact.contact_rule import ContactRule, decide
from sim.doubles.scripted_cell import probe_evidence

RULE = ContactRule()
STILL = (0.0, 0.0)
TURNING = (0.05, -0.1)


def evidence(rim, rises=(0.0, 0.0, 0.0, 0.0), drop=False, turns=STILL, depth=0.005, protrusion=0.0064):
    return ContactEvidence(
        rim_offset=rim,
        lateral_rise=rises,
        stopped=(False, False, False, False),
        sleeve_change=(-6.0 if drop else 0.0, 0.0, 0.0, 0.0),
        turn_angles=turns,
        socket_depth=depth,
        protrusion=protrusion,
    )


@pytest.mark.parametrize(
    ("measured", "state"),
    [
        (evidence(-0.0054), ContactState.SUCCESS),
        (evidence(0.0002, rises=(0.0, 0.0, 5.0, 0.0), drop=True, turns=TURNING), ContactState.PART),
        (evidence(-0.0064, rises=(0.0, 0.0, 0.0, 5.0), turns=TURNING), ContactState.LOST),
    ],
)
def test_probe_decides_state_with_normalised_probabilities(measured, state):
    probs = RULE.probabilities(measured)
    assert sum(probs.values()) == pytest.approx(1.0)
    assert decide(probs) is state
    assert probs[state] > 0.8


def test_turn_stall_separates_success_from_lost_at_equal_height():
    clamped = RULE.probabilities(evidence(-0.006, depth=0.008, protrusion=0.006))
    free = RULE.probabilities(evidence(-0.006, turns=TURNING, depth=0.008, protrusion=0.006))
    assert decide(clamped) is ContactState.SUCCESS
    assert decide(free) is ContactState.LOST


def test_thresholds_turn_raw_measurements_into_the_binary_features():
    blocked, dropped, stalled = RULE.features(
        evidence(0.0, rises=(4.5, 3.9, 0.0, 0.0), drop=True, turns=(math.radians(0.5), math.radians(-0.9)))
    )
    assert blocked == (True, False, False, False) and dropped and stalled
    assert not RULE.features(evidence(0.0, turns=(0.0, math.radians(1.5))))[2]


@pytest.mark.parametrize("state", [ContactState.SUCCESS, ContactState.PART, ContactState.LOST])
def test_the_scripted_cells_evidence_is_sure_or_ambiguous_as_it_says(state):
    sure = RULE.probabilities(probe_evidence(state, sure=True))
    unsure = RULE.probabilities(probe_evidence(state, sure=False))
    assert decide(sure) is state and sure[state] >= 0.95
    assert max(unsure.values()) < 0.8
