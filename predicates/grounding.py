"""One grounding function per PDDL predicate: readings in, a belief (value, confidence) out.

``GROUNDINGS`` is the registry, keyed by the PDDL predicate names of
``domain/disassembly.pddl``; a test checks it against the domain both ways.
A grounding's ``sensed_by`` names the knowledge predicate the problem builder
clears when the fact is unknown, so that the sensing action gets planned.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import product

from domain.observation import ContactState, FastenerKind, FastenerReading, Observation
from domain.state import Belief, Fact, State

GroundingFn = Callable[[Observation, tuple[str, ...]], Belief]

POSE_STD_MM = 1.0  # locate: Kalman 1-sigma below which the pose counts as known
AIM_MM = 1.5  # mate: tool axis offset below which the tool counts as aimed
CONTACT_N = 4.0  # insert: sleeve force above which the sleeve is down on something
TRUE = Belief(True)
FALSE = Belief(False)
UNKNOWN = Belief(False, 0.5)


@dataclass(frozen=True)
class Grounding:
    """A grounding function, the types of its arguments, its threshold and sensing action."""

    fn: GroundingFn
    signature: tuple[str, ...] = ("fastener",)
    threshold: float = 0.8
    sensed_by: str | None = None


def _reading(obs: Observation, args: tuple[str, ...]) -> FastenerReading:
    return obs.fasteners[args[-1]]


def _flag(value: bool) -> Belief:
    return TRUE if value else FALSE


def _probability(p: float | None) -> Belief:
    """Belief from a probability that the fact is true; ``None`` (never sensed) is unknown."""
    if p is None:
        return UNKNOWN
    return Belief(p >= 0.5, max(p, 1.0 - p))


def _contact(state: ContactState) -> GroundingFn:
    def ground(obs: Observation, args: tuple[str, ...]) -> Belief:
        probs = _reading(obs, args).contact_probs
        if not probs:
            return FALSE
        top = max(probs, key=lambda s: probs[s])
        return Belief(top is state, min(1.0, probs[top]))

    return ground


def _secured(obs: Observation, args: tuple[str, ...]) -> Belief:
    reading = _reading(obs, args)
    if reading.kind is FastenerKind.NUT:
        return _probability(reading.grasp_prob) if reading.grasp_prob is not None else FALSE
    return _contact(ContactState.SUCCESS)(obs, args)


def _obstructs(obs: Observation, args: tuple[str, ...]) -> Belief:
    p = obs.fasteners[args[1]].obstacle_probs.get(args[0])
    return FALSE if p is None else _probability(p)


def _target_clear(obs: Observation, args: tuple[str, ...]) -> Belief:
    return _probability(_reading(obs, args).clear_prob)


GROUNDINGS: dict[str, Grounding] = {
    "is-screw": Grounding(lambda o, a: _flag(_reading(o, a).kind is FastenerKind.SCREW)),
    "is-nut": Grounding(lambda o, a: _flag(_reading(o, a).kind is FastenerKind.NUT)),
    "mounted": Grounding(lambda o, a: _flag(o.tool.mounted.value == a[0]), ("tool",)),
    "hand-empty": Grounding(lambda o, a: Belief(o.tool.holding is None, o.tool.holding_prob), ()),
    "tool-idle": Grounding(lambda o, a: _flag(o.tool.committed_to is None and o.tool.holding is None), ()),
    "committed": Grounding(lambda o, a: _flag(o.tool.committed_to == a[0])),
    "holding": Grounding(lambda o, a: Belief(o.tool.holding == a[0], o.tool.holding_prob)),
    "located": Grounding(
        lambda o, a: _flag((s := _reading(o, a).pose_std_mm) is not None and s <= POSE_STD_MM)
    ),
    "target-clear": Grounding(_target_clear, sensed_by="located"),
    "obstructs": Grounding(_obstructs, ("obstacle", "fastener"), sensed_by="located"),
    "aimed": Grounding(lambda o, a: _flag((e := _reading(o, a).aim_error_mm) is not None and e <= AIM_MM)),
    "engaged": Grounding(
        lambda o, a: _flag((f := _reading(o, a).sleeve_force) is not None and f >= CONTACT_N)
    ),
    "clamped": Grounding(_contact(ContactState.SUCCESS)),
    "part-clamped": Grounding(_contact(ContactState.PART)),
    "lost": Grounding(_contact(ContactState.LOST)),
    "repositioned": Grounding(lambda o, a: _flag(_reading(o, a).force_estimate is not None)),
    "explored": Grounding(
        lambda o, a: _flag((s := _reading(o, a).explored_std_mm) is not None and s <= POSE_STD_MM)
    ),
    "grasped": Grounding(lambda o, a: FALSE if (p := _reading(o, a).grasp_prob) is None else _probability(p)),
    "secured": Grounding(_secured),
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

TOOLS = ("nut-runner", "gripper")
SENSED_BY: dict[str, str] = {name: g.sensed_by for name, g in GROUNDINGS.items() if g.sensed_by}
THRESHOLDS: dict[str, float] = {name: g.threshold for name, g in GROUNDINGS.items()}


def _arguments(obs: Observation, signature: tuple[str, ...]) -> Iterator[tuple[str, ...]]:
    pools = {"fastener": tuple(obs.fasteners), "obstacle": obs.obstacles, "tool": TOOLS}
    return product(*(pools[t] for t in signature))


def ground(obs: Observation) -> State:
    """Ground every predicate over every argument tuple; keep facts that are true or unknown."""
    beliefs: dict[Fact, Belief] = {}
    for name, grounding in GROUNDINGS.items():
        for args in _arguments(obs, grounding.signature):
            belief = grounding.fn(obs, args)
            if belief.value or belief.confidence < grounding.threshold:
                beliefs[Fact(name, args)] = belief
    kinds = {fid: r.kind.value for fid, r in obs.fasteners.items()}
    return State(fasteners=kinds, obstacles=obs.obstacles, beliefs=beliefs, thresholds=THRESHOLDS)
