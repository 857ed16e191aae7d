"""Cross-validation: where two modalities speak about one fact, combine them and name a disagreement.

He et al., "Embodied Intelligence in Disassembly: Multimodal Perception Cross-validation and
Continual Learning in Neuro-Symbolic TAMP" (2025): vision and force validate each other — a
camera judgement that contact contradicts is sensed again rather than acted on. Here each
modality gives its own :class:`~domain.state.Belief` of the fact, and :func:`cross_checked`
combines the two as independent evidence (their odds multiply, a flat prior), with one rule on
top: when **both** were decided (each at least the confidence its answer needs) and they say
opposite things, the result is a *disagreement* — held at confidence 0.5, so that the planner
treats the fact as unknown and plans the sensing action that observes it, whatever the odds
would say. The disagreement names both modalities and what each said; the trace and the viewer
show it, and the step whose grounding decides the fact again resolves it.

Where one modality abstains and the other decides, the product of odds usually decides with
it (an undecided image of a head the socket's rim reached is clear); where both agree, the
fact is known more surely than either alone. A modality with nothing to say (no evidence yet)
leaves the other's belief as it was.

The pairs grounded so far (docs/cross-validation.md):

* **target-clear**: the camera crop (:mod:`predicates.clearance`) and the touch of the
  socket's guarded descent, or of the open fingers' (:class:`~domain.evidence.ApproachEvidence`,
  :class:`TouchRule`).
* **located**: the camera's pose (locate's Kalman loop) and where search's lateral bumps put the
  head (eq. 12 of the neurosymbolic paper, :class:`BumpRule`): a pose the force contact
  contradicts is looked at again before anything aims at it.
* **clamped**: the contact-state model (:mod:`predicates.contact`), which reads every probe
  reading at once, and the probe's low-torque turn alone (:class:`TurnRule`): a socket that
  turned freely both ways is on nothing that holds it. Where the turn rules clamping out,
  part-clamped and lost are decided between the two (:func:`turn_checked`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from domain.evidence import ApproachEvidence, BumpEvidence, ContactEvidence
from domain.observation import ContactState
from domain.state import Belief
from predicates.contact.contact_rule import ContactRule, decide

#: confidence a disagreement is held at: no idea, whichever way the odds lean
HELD = 0.5
#: odds are clipped here so that a certain (1.0) opinion still combines
_EPS = 1e-6


@dataclass(frozen=True)
class Opinion:
    """One modality's belief of a fact, with the name the disagreement text gives it."""

    modality: str
    belief: Belief

    def p_true(self) -> float:
        """Return the probability this modality gives the fact being true."""
        b = self.belief
        return b.confidence if b.value else 1.0 - b.confidence



def cross_checked(
    first: Opinion, second: Opinion | None, need_true: float, need_false: float, *, words: tuple[str, str]
) -> Belief:
    """Return the fact's belief from two modalities (``second`` None: the first's alone).

    ``need_true``/``need_false`` are the confidences a true and a false answer need to be known
    (the predicate's thresholds); ``words`` names the two values in the disagreement text (e.g.
    ``("clear", "obstructed")``). A disagreement takes ``second``'s value, held at 0.5: the
    second modality is the newer, more direct one where this is used.
    """
    if second is None:
        return first.belief
    a, b = first.belief, second.belief
    decided_a = a.confidence >= (need_true if a.value else need_false)
    decided_b = b.confidence >= (need_true if b.value else need_false)
    source = " + ".join(s for s in (a.source or first.modality, b.source or second.modality) if s)
    if decided_a and decided_b and a.value != b.value:
        text = f"{_told(first, words)}, {_told(second, words)}"
        return Belief(b.value, HELD, source, _said(first, second), disagreement=text)
    p = _odds_product(first.p_true(), second.p_true())
    return Belief(p >= 0.5, max(p, 1.0 - p), source, _said(first, second))


def _told(opinion: Opinion, words: tuple[str, str]) -> str:
    """Return e.g. ``"image says clear at 0.98 (target-clear v2)"``."""
    b = opinion.belief
    by = f" ({b.source})" if b.source else ""
    return f"{opinion.modality} says {words[0] if b.value else words[1]} at {b.confidence:.2f}{by}"


def _odds_product(p: float, q: float) -> float:
    """Return the posterior of two independent opinions under a flat prior: odds multiply."""
    p = min(max(p, _EPS), 1.0 - _EPS)
    q = min(max(q, _EPS), 1.0 - _EPS)
    log_odds = math.log(p / (1.0 - p)) + math.log(q / (1.0 - q))
    return 1.0 / (1.0 + math.exp(-log_odds))


def _said(first: Opinion, second: Opinion) -> tuple[tuple[str, float], ...]:
    """Return each modality's probability of the fact, for the trace (e.g. ``(("image", 0.98), …)``)."""
    return ((first.modality, round(first.p_true(), 4)), (second.modality, round(second.p_true(), 4)))


@dataclass(frozen=True)
class TouchRule:
    """target-clear by touch: where the socket's guarded descent came to rest over a located head.

    The descent stops at the sleeve's contact force, a few newtons, so it rests on whatever lies
    over the rim's circle first. A rim at most ``reached`` above the located head top (plus
    ``sigmas`` of the pose's 1σ) met the head or the cover: nothing lay over the circle. A rim at
    least ``over`` above it stood on something: the thinnest obstacle a pack holds, a 4 mm
    cable, stands 8 mm over the head (sim/pack_generator.py), a part-clamped rim on the top
    itself. Between the two the touch says nothing.

    The gripper's open fingers come down beside a nut's flats to the grasp depth, force-guarded
    in the same way (``ApproachEvidence.fingers``): the flats leave them nothing to rest on, so a
    stop at least ``short`` above that depth met something lying beside the nut, where the
    fingers must go: obstructed for the fingers, though nothing may lie over the top.
    """

    reached: float = 0.001  # m
    over: float = 0.003  # m
    # m above the grasp depth at which the open fingers' stop says something lies beside the nut
    # (the 4 N guard stops them on the first thing they meet; a sound grasp never stops)
    short: float = 0.001
    sigmas: float = 2.0
    confidence: float = 0.99  # how sure a touch is of what it felt

    name: str = "touch"
    version: str = "1"

    def clear(self, evidence: ApproachEvidence | None) -> Belief | None:
        """Return the touch's belief that nothing lies over the head, or None (no say)."""
        if evidence is None:
            return None
        slack = self.sigmas * evidence.pose_std
        source = f"{self.name} v{self.version}"
        if evidence.fingers:  # the fingers came down beside the flats: only a stop says anything
            return Belief(False, self.confidence, source) if evidence.rim_offset >= self.short else None
        if evidence.rim_offset <= self.reached + slack:
            return Belief(True, self.confidence, source)
        if evidence.rim_offset >= self.over + slack:
            return Belief(False, self.confidence, source)
        return None


@dataclass(frozen=True)
class BumpRule:
    """located by force: where search's bumps put the head, against the camera's located pose.

    Search slides the socket on the cover until the sleeve meets the head's flank, and eq. 12 of
    the neurosymbolic paper takes the centre from the force's direction, t_S − (r_S + r_B)·t_F.
    Its error is about half the difference of a head's corner radius and apothem (r_B is their
    mean: 0.6 mm on an M10) plus the sleeve's play, so an estimate within ``agree`` (plus
    ``sigmas`` of the located 1σ) of the located head top says the camera's pose is right: the
    head is where it was seen. One at least ``elsewhere`` away (plus the same slack) says it is
    not, whatever the Kalman loop's σ claims: the camera pose is contradicted by the force
    contact, and looked at again (He et al.'s re-estimation) before anything aims at it. Between
    the two the bumps say nothing.
    """

    agree: float = 0.001  # m
    elsewhere: float = 0.003  # m: three times what eq. 12 is off by on the largest head
    sigmas: float = 2.0
    confidence: float = 0.99

    name: str = "eq. 12"
    version: str = "1"

    def located(self, evidence: BumpEvidence | None) -> Belief | None:
        """Return the bumps' belief that the head is at the located pose, or None (no say)."""
        if evidence is None:
            return None
        slack = self.sigmas * evidence.pose_std
        source = f"{self.name} v{self.version}, {evidence.bumps} bump(s) {evidence.offset * 1000:.1f} mm off"
        if evidence.offset <= self.agree + slack:
            return Belief(True, self.confidence, source)
        if evidence.offset >= self.elsewhere + slack:
            return Belief(False, self.confidence, source)
        return None


@dataclass(frozen=True)
class TurnRule:
    """clamped by the probe's turn test alone: a socket held by a head's flats does not turn.

    The probe turns the socket slowly both ways with at most a share of the drawing's breakaway
    torque (``primitives/contact/sleeve_contact.py``, ``turn_test``), which a head on its thread
    holds. A socket whose ribs sit on the flats therefore stalls both ways; a rib rubbing on a
    corner slips one way; a socket on nothing that holds it goes the whole turn both ways (about
    14° and 27°). One that went at least ``free`` both ways is not clamped, whatever the forces and
    the rim's height say: a socket slid off a head's edge by a fumble, its rim against the flank
    at about the clamped depth, looks clamped to every other reading. A stall says nothing sure
    here (a rim pressed on the top or wedged beside the head stalls too), so the rule is silent.

    Once a clamp is ruled out, part and lost remain. Where the model had called the contact
    clamped, its reading of this evidence is the one the turn contradicted, so what it leaves over
    says little; the two are then told apart by ``heights``, the geometric rule, which sets the
    rim's height against where each state puts it (on the head top, or on the cover beside it).
    """

    free: float = math.radians(5.0)  # rad each way: a coupled socket stalls within 1° (its play)
    confidence: float = 0.99
    heights: ContactRule = field(default_factory=ContactRule)

    name: str = "turn"
    version: str = "1"

    def clamped(self, evidence: ContactEvidence | None) -> Belief | None:
        """Return the turn's belief that the socket is clamped (only ever "not"), or None (no say)."""
        if evidence is None or not all(abs(a) >= self.free for a in evidence.turn_angles):
            return None
        return Belief(False, self.confidence, f"{self.name} v{self.version}")


def turn_checked(
    probs: Mapping[ContactState, float], evidence: ContactEvidence, turn: TurnRule | None
) -> dict[ContactState, float]:
    """Return the contact-state odds the cell acts on: the model's, unless the turn rules out a clamp.

    A ruled-out clamp leaves part and lost at the model's odds between the two, or at the rule's
    where the model had called it clamped (:class:`TurnRule`). The grounding also names the
    disagreement when the model was sure of the clamp (``predicates/grounding.py``); the skill
    benches decide from these odds.
    """
    if turn is None or turn.clamped(evidence) is None:
        return dict(probs)
    if decide(probs) is ContactState.SUCCESS:
        return given_not_clamped(turn.heights.probabilities(evidence))
    return given_not_clamped(probs)


def given_not_clamped(probs: Mapping[ContactState, float]) -> dict[ContactState, float]:
    """Return the contact-state probabilities once clamping is ruled out: part and lost renormalised."""
    part, lost = probs[ContactState.PART], probs[ContactState.LOST]
    total = part + lost
    if total <= 0.0:
        return {ContactState.SUCCESS: 0.0, ContactState.PART: 0.5, ContactState.LOST: 0.5}
    return {ContactState.SUCCESS: 0.0, ContactState.PART: part / total, ContactState.LOST: lost / total}
