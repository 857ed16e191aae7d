"""A problem that is read-only from here on, so that its kind is computed once.

unified-planning recomputes ``Problem.kind`` (a walk over every expression of the problem) on
each access, and one solve reads it about a dozen times: the compilers' and the engine's
checks, the PDDL writer, the planner's own check. A solve never changes its problem, so the
first answer holds for the rest.
"""

from __future__ import annotations

from unified_planning.model import Problem, ProblemKind

_KIND = "_sealed_kind"


class SealedProblem(Problem):  # type: ignore[misc]
    """A :class:`~unified_planning.model.Problem` whose kind is computed on first use and kept."""

    @property
    def kind(self) -> ProblemKind:
        """Return the problem's kind, walked once."""
        cached = self.__dict__.get(_KIND)
        if cached is None:
            cached = self.__dict__[_KIND] = super().kind
        return cached


def sealed(problem: Problem) -> Problem:
    """Mark ``problem`` read-only (in place) and return it; a problem of another class is left alone.

    Changing a sealed problem afterwards would leave its kind stale: seal only what is solved.
    """
    if type(problem) is Problem:
        problem.__class__ = SealedProblem
    return problem
