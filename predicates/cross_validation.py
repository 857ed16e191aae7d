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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from domain.evidence import ApproachEvidence
from domain.state import Belief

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
