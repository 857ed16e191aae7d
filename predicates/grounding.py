"""One grounding function per PDDL predicate: readings in, a belief (value, confidence) out.

``GROUNDINGS`` is the registry, keyed by the PDDL predicate names of
``domain/disassembly.pddl``; a test checks it against the domain both ways. The
contact-state predicates (clamped, part-clamped, lost, and secured for screws) are
grounded from the probe's :class:`~domain.evidence.ContactEvidence` by a
:class:`~predicates.contact.contact_classifier.ContactClassifier` chosen by mode
(:data:`GROUNDING_MODES`); the names and signatures are the same in every mode.
target-clear and obstructs are grounded from locate's camera crop
(:class:`~domain.evidence.ClearanceEvidence`) by a
:class:`~predicates.clearance.clearance_classifier.ClearanceClassifier` of the same mode;
locate's ``obstacle_probs`` only names the obstacle that obstructs.
A grounding's ``sensed_by`` names the knowledge predicate the problem builder
clears when the fact is unknown, so that the sensing action gets planned; its ``tested_by``
names the action that tests an unknown fact by acting once that sensing action has looked again
without deciding it (the planner then assumes the fact, so that the test gets planned).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from itertools import product

from domain.errors import lookup
from domain.observation import ContactState, FastenerKind, FastenerReading, Observation
from domain.state import DEFAULT_THRESHOLD, Belief, Fact, State
from domain.tool_rack import TOOL_RACK, tools_for
from predicates.clearance.clearance_classifier import CachedClearance, ClearanceClassifier
from predicates.clearance.clearance_rule import ClearanceRule
from predicates.contact.contact_classifier import CachedContact, ContactClassifier
from predicates.contact.contact_rule import ContactRule, decide
from predicates.cross_validation import (
    HELD,
    BumpRule,
    Opinion,
    TouchRule,
    TurnRule,
    cross_checked,
    turn_checked,
)

GroundingFn = Callable[[Observation, tuple[str, ...]], Belief]

POSE_STD_MM = 1.0  # locate: Kalman 1-sigma below which the pose counts as known
AIM_MM = 1.5  # mate: tool axis offset below which the tool counts as aimed
CONTACT_N = 4.0  # insert: sleeve force above which the sleeve is down on something
TRUE = Belief(True)
FALSE = Belief(False)
UNKNOWN = Belief(False, 0.5)


@dataclass(frozen=True)
class Grounding:
    """A grounding function, the types of its arguments, its threshold(s) and sensing action.

    ``false_threshold`` is the confidence a false answer needs, where it differs from a true
    one's (:class:`~domain.state.State`). ``tested_by`` is the action that finds an unknown fact
    out by acting on it when looking again would not (push: it moves what lies over the head, or
    finds nothing to move, and looks again).
    """

    fn: GroundingFn
    signature: tuple[str, ...] = ("fastener",)
    threshold: float = DEFAULT_THRESHOLD
    sensed_by: str | None = None
    false_threshold: float | None = None
    tested_by: str | None = None
    test_rank: int = 0  # of one fastener's facts to test by acting, the lowest rank's are tested first
    tested_on: tuple[str, ...] = ()  # the fastener kinds the test applies to (empty: every kind)

    def needs(self, value: bool) -> float:
        """Return the confidence an answer ``value`` needs to be known."""
        return self.false_threshold if not value and self.false_threshold is not None else self.threshold


def _reading(obs: Observation, args: tuple[str, ...]) -> FastenerReading:
    return obs.fasteners[args[-1]]


def _flag(value: bool) -> Belief:
    return TRUE if value else FALSE


def _probability(p: float | None) -> Belief:
    """Belief from a probability that the fact is true; ``None`` (never sensed) is unknown."""
    if p is None:
        return UNKNOWN
    return Belief(p >= 0.5, max(p, 1.0 - p))


def _state_belief(probs: Mapping[ContactState, float], state: ContactState, source: str) -> Belief:
    """Return the belief that the contact state is ``state``: true when it is the most probable."""
    top = decide(probs)
    said = tuple((s.value, round(p, 4)) for s, p in probs.items())
    return Belief(top is state, min(1.0, probs[top]), source, said)


def _contact(classifier: ContactClassifier, state: ContactState, turn: TurnRule | None = None) -> GroundingFn:
    """Ground one contact state from the probe's evidence, cross-checked with the turn test when given.

    With a ``turn`` (docs/cross-validation.md), a socket that turned freely both ways is not
    clamped: clamped is :func:`~predicates.cross_validation.cross_checked` between the model and
    the turn (a model sure of the clamp is a disagreement, held unknown), and part-clamped and
    lost are decided between the two as :func:`~predicates.cross_validation.turn_checked` says.
    """
    source = f"{classifier.name} v{classifier.version}"

    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        evidence = _reading(obs, args).contact_evidence
        if evidence is None:
            return FALSE
        probs = classifier.probabilities(evidence)
        model = _state_belief(probs, state, source)
        felt = turn.clamped(evidence) if turn is not None else None
        if turn is None or felt is None:
            return model
        if state is ContactState.SUCCESS:
            return cross_checked(
                Opinion("contact model", model), Opinion("turn", felt), DEFAULT_THRESHOLD, DEFAULT_THRESHOLD,
                words=("clamped", "not clamped"),
            )
        rule = turn.heights
        by = f"{rule.name} v{rule.version}" if decide(probs) is ContactState.SUCCESS else source
        return _state_belief(turn_checked(probs, evidence, turn), state, f"{by} + {felt.source}")

    return ground


def _secured(classifier: ContactClassifier, turn: TurnRule | None = None) -> GroundingFn:
    clamped = _contact(classifier, ContactState.SUCCESS, turn)

    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        reading = _reading(obs, args)
        if reading.kind is FastenerKind.NUT and not TOOL_RACK[obs.tool.mounted.value].spindle:
            return _probability(reading.grasp_prob) if reading.grasp_prob is not None else FALSE
        return clamped(obs, args)  # a screw, or a nut in a deep socket

    return ground


def _clear(classifier: ClearanceClassifier, touch: TouchRule | None = None) -> GroundingFn:
    """Ground target-clear from the camera's crop, cross-checked with the socket's touch when it has one.

    A reading without a crop keeps its ``clear_prob``. The touch (:class:`TouchRule`) is where the
    socket's guarded descent came to rest over the located head; the two combine as
    :func:`~predicates.cross_validation.cross_checked` says, the touch being the newer.

    With the touch, a crop called obstructed while locate names no obstacle over the head is a
    disagreement (held at 0.5): there is nothing the cell could push off it, so a confident
    "obstructed" would hand a sound fastener over untried, and a model can be sure of a crop it
    misreads (a sound M14 beside a cabled neighbour at 0.9995 obstructed, the height map clear).
    The planner looks again and then lets the descent's touch decide.
    """
    source = f"{classifier.name} v{classifier.version}"

    def image(reading: FastenerReading) -> Belief:
        if reading.clearance_evidence is None:
            return _probability(reading.clear_prob)
        p = classifier.clear_probability(reading.clearance_evidence)
        said = (("clear", round(p, 4)), ("obstructed", round(1.0 - p, 4)))
        if touch is not None and 1.0 - p >= DEFAULT_THRESHOLD and not reading.obstacle_probs:
            why = f"image says obstructed at {1.0 - p:.2f} ({source}), locate sees no obstacle over it"
            return Belief(False, HELD, source, said, disagreement=why)
        return Belief(p >= 0.5, max(p, 1.0 - p), source, said)

    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        reading = _reading(obs, args)
        seen = image(reading)
        felt = touch.clear(reading.approach_evidence) if touch is not None else None
        if felt is None:
            return seen
        return cross_checked(
            Opinion("image", seen), Opinion("touch", felt), classifier.clear_threshold, DEFAULT_THRESHOLD,
            words=("clear", "obstructed"),
        )

    return ground


def _obstructs(classifier: ClearanceClassifier, touch: TouchRule | None = None) -> GroundingFn:
    """Ground obstructs(o, f): the obstacle named by locate (or the touch) lies over f.

    Whether it does is what target-clear says of f (the crop, cross-checked with the touch).
    """
    clear = _clear(classifier, touch)

    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        reading = obs.fasteners[args[1]]
        p = reading.obstacle_probs.get(args[0])
        if p is None:
            return FALSE
        if reading.clearance_evidence is None and reading.approach_evidence is None:
            return _probability(p)
        belief = clear(obs, args[1:])
        return dataclasses.replace(belief, value=not belief.value)

    return ground


def _located(bumps: BumpRule | None = None) -> GroundingFn:
    """Ground located from the Kalman loop's σ, cross-checked with search's bumps when given.

    With ``bumps`` (docs/cross-validation.md) a located pose that eq. 12's estimate puts the head
    far from is a disagreement, held unknown: the planner looks again (locate) before a tool is
    aimed at that pose. A committed tool goes on from the estimate (re-insert needs no pose).
    """

    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        reading = _reading(obs, args)
        std = reading.pose_std_mm
        seen = Belief(std is not None and std <= POSE_STD_MM, 1.0, "locate")
        felt = bumps.located(reading.bump_evidence) if bumps is not None else None
        if felt is None:
            return seen
        return cross_checked(
            Opinion("camera", seen), Opinion("force", felt), DEFAULT_THRESHOLD, DEFAULT_THRESHOLD,
            words=("the head at the located pose", "it elsewhere"),
        )

    return ground


def _tool_idle(obs: Observation, args: tuple[str, ...]) -> Belief:
    return _flag(obs.tool.committed_to is None and obs.tool.holding is None)


def _aimed(obs: Observation, args: tuple[str, ...]) -> Belief:
    error = _reading(obs, args).aim_error_mm
    return _flag(error is not None and error <= AIM_MM)


def _turns(obs: Observation, args: tuple[str, ...]) -> Belief:
    """Ground turns(t, f) from the drawing's expected torque and the rack's capacities.

    Static but for one piece of evidence: fingers that slipped round a nut leave it to a socket.
    """
    reading = obs.fasteners[args[1]]
    tools = tools_for(
        reading.kind.value, reading.size, reading.expected_torque, fingers_slipped=reading.fingers_slipped
    )
    return _flag(args[0] in tools)


def _grasped(obs: Observation, args: tuple[str, ...]) -> Belief:
    p = _reading(obs, args).grasp_prob
    return FALSE if p is None else _probability(p)


def groundings(
    contact: ContactClassifier,
    clearance: ClearanceClassifier | None = None,
    touch: TouchRule | None = None,
    turn: TurnRule | None = None,
    bumps: BumpRule | None = None,
) -> dict[str, Grounding]:
    """Return the registry with the contact state grounded by ``contact``, target-clear by ``clearance``.

    A "clear" answer of ``clearance`` abstains below its ``clear_threshold`` (the predicate's
    threshold), since a falsely clear head sends the tool into a cable; an "obstructed" answer
    needs what any fact needs, since it only sends the planner to push. obstructs is grounded
    from the same crop: its false answer says what target-clear's clear one says and needs the
    same confidence, and an undecided obstructs is tested by push once locate has looked twice.
    
    With a ``touch`` (cross-validation, docs/cross-validation.md) target-clear and obstructs are
    cross-checked with where the socket's guarded descent came to rest, and an undecided
    target-clear is tested by that descent (insert) once locate has looked twice: the descent
    stops on the first few newtons, so it feels a cable before pressing on it. Without one,
    nothing tests it: it stays unknown, and the fastener is handed over.

    With a ``turn`` the contact state is cross-checked with the probe's turn test
    (:class:`~predicates.cross_validation.TurnRule`, :func:`_contact`), and with ``bumps`` the
    located pose with where search's bumps put the head (:func:`_located`).
    """
    clearance = clearance or CachedClearance(ClearanceRule())
    return {
        "is-screw": Grounding(lambda o, a: _flag(_reading(o, a).kind is FastenerKind.SCREW)),
        "is-nut": Grounding(lambda o, a: _flag(_reading(o, a).kind is FastenerKind.NUT)),
        "turns": Grounding(_turns, ("tool", "fastener")),
        "mounted": Grounding(lambda o, a: _flag(o.tool.mounted.value == a[0]), ("tool",)),
        "hand-empty": Grounding(lambda o, a: Belief(o.tool.holding is None, o.tool.holding_prob), ()),
        "tool-idle": Grounding(_tool_idle, ()),
        "committed": Grounding(lambda o, a: _flag(o.tool.committed_to == a[0])),
        "holding": Grounding(lambda o, a: Belief(o.tool.holding == a[0], o.tool.holding_prob)),
        "located": Grounding(_located(bumps)),
        "target-clear": Grounding(
            _clear(clearance, touch), threshold=clearance.clear_threshold, sensed_by="located",
            false_threshold=DEFAULT_THRESHOLD, tested_by="insert" if touch is not None else None,
            # a nut's test is the fingers' (explore's and grasp's guarded descents) or the socket's
            test_rank=1,
        ),
        "obstructs": Grounding(
            _obstructs(clearance, touch), ("obstacle", "fastener"), sensed_by="located",
            false_threshold=clearance.clear_threshold, tested_by="push",
        ),
        "aimed": Grounding(_aimed),
        "engaged": Grounding(
            lambda o, a: _flag((f := _reading(o, a).sleeve_force) is not None and f >= CONTACT_N)
        ),
        "clamped": Grounding(_contact(contact, ContactState.SUCCESS, turn)),
        "part-clamped": Grounding(_contact(contact, ContactState.PART, turn)),
        "lost": Grounding(_contact(contact, ContactState.LOST, turn)),
        "repositioned": Grounding(lambda o, a: _flag(_reading(o, a).force_estimate is not None)),
        "explored": Grounding(
            lambda o, a: _flag((s := _reading(o, a).explored_std_mm) is not None and s <= POSE_STD_MM)
        ),
        "grasped": Grounding(_grasped),
        "secured": Grounding(_secured(contact, turn)),
        "unfastened": Grounding(
            lambda o, a: _flag(
                (r := _reading(o, a)).travel_mm is not None
                and r.engaged_length_mm is not None
                and r.travel_mm >= r.engaged_length_mm
            )
        ),
        "removed": Grounding(lambda o, a: _flag(_reading(o, a).in_bin)),
        "needs-person": Grounding(lambda o, a: _flag(_reading(o, a).fault is not None)),
        "handed-over": Grounding(lambda o, a: _flag(_reading(o, a).handed_over)),
        "done": Grounding(lambda o, a: _flag(_reading(o, a).in_bin or _reading(o, a).handed_over)),
    }


#: a mode's "-solo" twin grounds every fact from one modality (no cross-validation): the baseline
SOLO = "-solo"
GROUNDING_MODES = ("geometric", "neural", f"geometric{SOLO}", f"neural{SOLO}")
DEFAULT_MODE = "neural"

GROUNDINGS = groundings(
    CachedContact(ContactRule()), CachedClearance(ClearanceRule()), TouchRule(), TurnRule(), BumpRule()
)
TOOLS = tuple(TOOL_RACK)
SENSED_BY: dict[str, str] = {name: g.sensed_by for name, g in GROUNDINGS.items() if g.sensed_by}
THRESHOLDS: dict[str, float] = {name: g.threshold for name, g in GROUNDINGS.items()}


def _arguments(obs: Observation, signature: tuple[str, ...]) -> Iterator[tuple[str, ...]]:
    pools = {"fastener": tuple(obs.fasteners), "obstacle": obs.obstacles, "tool": TOOLS}
    return product(*(pools[t] for t in signature))


def contact_classifier(mode: str) -> ContactClassifier:
    """Return the contact-state grounding of ``mode`` (the neural one loads its shipped weights)."""
    lookup({m: m for m in GROUNDING_MODES}, mode, "grounding mode")
    if mode.removesuffix(SOLO) == "geometric":
        return CachedContact(ContactRule())
    from predicates.contact.contact_net import load_contact_net  # torch loads only when asked

    return CachedContact(load_contact_net())


def clearance_classifier(mode: str) -> ClearanceClassifier:
    """Return the target-clear grounding of ``mode`` (the neural one loads its shipped weights)."""
    lookup({m: m for m in GROUNDING_MODES}, mode, "grounding mode")
    if mode.removesuffix(SOLO) == "geometric":
        return CachedClearance(ClearanceRule())
    from predicates.clearance.clearance_net import load_clearance_net  # torch loads only when asked

    return CachedClearance(load_clearance_net())


class Grounder:
    """Grounds every predicate of a registry over every argument tuple of an observation."""

    def __init__(self, registry: dict[str, Grounding]) -> None:
        self.registry = registry
        self.thresholds = {name: g.threshold for name, g in registry.items()}
        self.false_thresholds = {
            name: g.false_threshold for name, g in registry.items() if g.false_threshold is not None
        }
        # in order of precedence (problem_builder.initial_facts): a push settles what lies over a head
        # before the socket's touch is asked to
        tested = sorted((g.test_rank, name) for name, g in registry.items() if g.tested_by)
        self.tested_by = {name: registry[name].tested_by or "" for _, name in tested}
        self.tested_on = {name: g.tested_on for name, g in registry.items() if g.tested_by and g.tested_on}

    def __call__(self, obs: Observation) -> State:
        """Ground every predicate; keep the facts that are true or unknown."""
        beliefs: dict[Fact, Belief] = {}
        for name, grounding in self.registry.items():
            for args in _arguments(obs, grounding.signature):
                belief = grounding.fn(obs, args)
                if belief.value or belief.confidence < grounding.needs(False):
                    beliefs[Fact(name, args)] = belief
        kinds = {fid: r.kind.value for fid, r in obs.fasteners.items()}
        return State(kinds, obs.obstacles, beliefs, self.thresholds, self.false_thresholds)


def grounder(mode: str = DEFAULT_MODE) -> Grounder:
    """Return the grounder of ``mode``: ``geometric`` (hand-set rules) or ``neural`` (torch models).

    Both cross-validate where two modalities speak of one fact; ``geometric-solo`` and
    ``neural-solo`` do not (each fact from its one modality, the ablation of docs/cross-validation.md).
    """
    solo = mode.endswith(SOLO)
    touch, bumps = (None, None) if solo else (TouchRule(), BumpRule())
    return Grounder(
        groundings(contact_classifier(mode), clearance_classifier(mode), touch, turn_check(mode), bumps)
    )


def turn_check(mode: str) -> TurnRule | None:
    """Return the turn test the contact state of ``mode`` is cross-checked with (None in a solo mode)."""
    return None if mode.endswith(SOLO) else TurnRule()


ground = Grounder(GROUNDINGS)
TESTED_BY: dict[str, str] = ground.tested_by  # in order of precedence
TESTED_ON: dict[str, tuple[str, ...]] = ground.tested_on
