"""The symbolic state: ground facts with confidences, and which of them count as known."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType

DEFAULT_THRESHOLD = 0.8


@dataclass(frozen=True, order=True)
class Fact:
    """A ground atom, e.g. ``Fact("located", ("s1",))``.

    Facts live in the planner's sets, hashed and compared millions of times per plan request,
    so the hash is computed once and equality looks at it first; a pickled fact recomputes it,
    because string hashes differ between processes.
    """

    predicate: str
    args: tuple[str, ...] = ()
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_hash", hash((self.predicate, self.args)))

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if other.__class__ is not Fact:
            return NotImplemented
        assert isinstance(other, Fact)
        return self._hash == other._hash and self.predicate == other.predicate and self.args == other.args

    def __reduce__(self) -> tuple[type[Fact], tuple[str, tuple[str, ...]]]:
        return Fact, (self.predicate, self.args)

    def __str__(self) -> str:
        return f"({' '.join((self.predicate, *self.args))})"

    @classmethod
    def parse(cls, text: str) -> Fact:
        """Parse ``"(located s1)"`` or ``"located s1"``."""
        parts = text.strip().strip("()").split()
        if not parts:
            raise ValueError(f"empty fact {text!r}")
        return cls(parts[0], tuple(parts[1:]))


@lru_cache(maxsize=1 << 16)
def unary(predicate: str, name: str) -> Fact:
    """Return the fact ``(predicate name)``, one shared object per fact.

    The planner's loops ask for ``(done f)`` of every fastener at every replan, and a fact costs
    a dataclass to build.
    """
    return Fact(predicate, (name,))


@dataclass(frozen=True)
class Belief:
    """A grounded truth value and how sure the grounding is of it (0.5 = no idea)."""

    value: bool
    confidence: float = 1.0
    source: str = ""  # the grounding that gave it, when not a plain reading (e.g. "contact-rule v1")
    # what that grounding said per class (e.g. (("success", 0.62), ("part", 0.30), ("lost", 0.08)))
    probabilities: tuple[tuple[str, float], ...] = ()
    # two modalities decided the fact and said opposite things (predicates/cross_validation.py):
    # who said what; the belief is then held unknown until a sensing action decides it again
    disagreement: str = ""

    def __post_init__(self) -> None:
        if not 0.0 <= self.confidence <= 1.0:
            raise ValueError(f"confidence {self.confidence} outside [0, 1]")


@dataclass(frozen=True)
class State:
    """Objects of the pack and the belief in every ground fact that was grounded.

    A fact is *known* when its belief's confidence reaches the threshold of its
    predicate; otherwise it is unknown and the problem builder hands it to the
    sensing action that observes it. Facts not listed are known false. A predicate
    whose two answers cost differently when wrong has a second threshold for its
    *false* answers (``false_thresholds``): target-clear's "clear" must be near
    certain, since a falsely clear head sends the tool into a cable, while its
    "obstructed" only sends the planner to push, and needs what any fact needs.
    """

    fasteners: Mapping[str, str]  # id -> "screw" | "nut"
    obstacles: tuple[str, ...] = ()
    beliefs: Mapping[Fact, Belief] = field(default_factory=dict)
    thresholds: Mapping[str, float] = field(default_factory=dict)
    false_thresholds: Mapping[str, float] = field(default_factory=dict)  # where a false answer differs

    def __post_init__(self) -> None:
        object.__setattr__(self, "fasteners", MappingProxyType(dict(self.fasteners)))
        object.__setattr__(self, "beliefs", MappingProxyType(dict(self.beliefs)))
        object.__setattr__(self, "thresholds", MappingProxyType(dict(self.thresholds)))
        object.__setattr__(self, "false_thresholds", MappingProxyType(dict(self.false_thresholds)))

    def threshold(self, predicate: str, value: bool = True) -> float:
        """Return the confidence an answer ``value`` for a fact of ``predicate`` needs to be known."""
        if not value and predicate in self.false_thresholds:
            return self.false_thresholds[predicate]
        return self.thresholds.get(predicate, DEFAULT_THRESHOLD)

    def is_known(self, fact: Fact) -> bool:
        """Return whether the fact's value is known (confident enough, or not grounded = false)."""
        belief = self.beliefs.get(fact)
        return belief is None or belief.confidence >= self.threshold(fact.predicate, belief.value)

    def holds(self, fact: Fact) -> bool:
        """Return whether the fact is known to be true."""
        belief = self.beliefs.get(fact)
        return belief is not None and belief.value and self.is_known(fact)

    def true_facts(self) -> frozenset[Fact]:
        """Return every fact known to be true."""
        return self.known_and_unknown()[0]

    def known_and_unknown(self) -> tuple[frozenset[Fact], frozenset[Fact]]:
        """Return the facts known to be true and the unknown ones, in one pass over the beliefs."""
        # the rule of :meth:`threshold`, inlined: this runs over every belief at every replan
        thresholds, false_thresholds = self.thresholds, self.false_thresholds
        true: list[Fact] = []
        unknown: list[Fact] = []
        for fact, belief in self.beliefs.items():
            predicate = fact.predicate
            if not belief.value and predicate in false_thresholds:
                need = false_thresholds[predicate]
            else:
                need = thresholds.get(predicate, DEFAULT_THRESHOLD)
            if belief.confidence < need:
                unknown.append(fact)
            elif belief.value:
                true.append(fact)
        return frozenset(true), frozenset(unknown)

    def unknown_facts(self) -> frozenset[Fact]:
        """Return every fact whose confidence is below its threshold."""
        return self.known_and_unknown()[1]

    def confidence(self, fact: Fact) -> float:
        """Return the confidence of a fact (1.0 for facts not grounded)."""
        belief = self.beliefs.get(fact)
        return 1.0 if belief is None else belief.confidence


def state_from_facts(
    fasteners: Mapping[str, str], facts: Iterable[Fact | str], obstacles: Iterable[str] = ()
) -> State:
    """Build a fully confident state from true facts (for tests, plan requests and benchmarks)."""
    parsed = [f if isinstance(f, Fact) else Fact.parse(f) for f in facts]
    return State(fasteners=fasteners, obstacles=tuple(obstacles), beliefs={f: Belief(True) for f in parsed})
