"""The one error root of unfasten and its shallow subclasses.

Faults are exceptions; outcomes are data. The tree::

    UnfastenError                 every fault raised by unfasten
    ├── PddlError                 a PDDL text that cannot be read (file, line, column, expected)
    ├── UnsupportedPddlError      PDDL that no installed engine or compiler can take
    ├── UnknownNameError          a name not in a registry (with a "did you mean" hint)
    ├── InvalidStateError         a state or goal description that names objects or arities wrongly
    ├── ScenarioError             a scenario file with a bad field (file, line, field)
    ├── RegistryMismatchError     registries and the PDDL domain disagree
    ├── PlanValidationError       a plan failed validation (never dispatched)
    ├── BackendError              the robot backend failed (lost connection, sim crash)
    ├── SafetyLimitError          a command would exceed a force or torque limit
    │   └── ProtectiveStopError   the controller stopped a motion that breached a protective limit
    ├── TemplateMissError         a cache-only plan needed a template not cached yet (caught inside)
    ├── PlanningLimitError        a solve killed at its hard deadline or memory cap (says in which phase)
    ├── CampaignError             a campaign that cannot start: bad store URL, unreachable Ray cluster
    └── RequestRefusedError       the service refuses a request about its runs
        ├── NotFoundError         no such run, step or telemetry
        ├── UnauthorizedError     a mutating request without the configured API key
        ├── RunEndedError         the run already ended: it takes no more steps and cannot be cancelled
        ├── CapacityError         every run slot is taken; try again later
        ├── PlannerBusyError      every planner worker is busy and the queue is full; try again later
        ├── TooLargeError         a request body above the configured size
        └── RateLimitedError      a client above its request rate; try again after ``retry_after``

The HTTP mapping of these lives only in ``api/problem_details.py``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    from domain.protective_stop import ProtectiveStop

T = TypeVar("T")
NAME_ECHO = 200  # characters of an unknown name echoed back: an error never grows with its input


class UnfastenError(Exception):
    """Root of every fault raised by unfasten."""


class PddlError(UnfastenError):
    """A PDDL text that cannot be read; says where and what was expected."""

    def __init__(
        self,
        message: str,
        *,
        source: str = "<pddl>",
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.source = source
        self.line = line
        self.column = column
        self.detail = message
        where = source
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        super().__init__(f"{where}: {message}")


class UnsupportedPddlError(UnfastenError):
    """PDDL that is well formed but uses a requirement no engine here supports."""

    def __init__(self, requirement: str, message: str) -> None:
        self.requirement = requirement
        super().__init__(message)


class UnknownNameError(UnfastenError, KeyError):
    """A name that is not registered, with the closest registered names."""

    def __init__(self, kind: str, name: str, choices: Iterable[str]) -> None:
        self.kind = kind
        self.name = name[:NAME_ECHO] + ("…" if len(name) > NAME_ECHO else "")
        self.choices = sorted(choices)
        close = difflib.get_close_matches(self.name, self.choices, n=3, cutoff=0.5)
        hint = f" did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        known = ", ".join(self.choices) if len(self.choices) <= 12 else f"{len(self.choices)} names"
        self.message = f"unknown {kind} {self.name!r};{hint} (known: {known})"
        super().__init__(self.message)

    def __str__(self) -> str:
        """Return the message without KeyError's quoting."""
        return self.message


class ScenarioError(UnfastenError):
    """A scenario file that does not validate; names file, line and field of each problem.

    ``source``, ``line`` and ``field`` are those of the first problem; ``problems`` holds every
    problem of the file as ``file:line (field f): message`` lines, so that one fix-and-rerun
    round mends them all.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str = "<scenario>",
        line: int | None = None,
        field: str = "",
        more: Iterable[str] = (),
    ) -> None:
        self.source = source
        self.line = line
        self.field = field
        first = scenario_problem(message, source, line, field)
        self.problems = (first, *more)
        count = len(self.problems)
        super().__init__(first if count == 1 else f"{count} problems:\n" + "\n".join(self.problems))


def scenario_problem(message: str, source: str, line: int | None, field: str) -> str:
    """Return one scenario problem as ``file:line (field f): message``."""
    where = source if line is None else f"{source}:{line}"
    at = f" (field {field})" if field else ""
    return f"{where}{at}: {message}"


class InvalidStateError(UnfastenError):
    """A state or goal description whose facts name unknown objects, reuse names or miscount arguments."""


class RegistryMismatchError(UnfastenError):
    """A registry names something the domain does not, or misses something it does."""

    def __init__(self, kind: str, missing: Iterable[str], extra: Iterable[str]) -> None:
        self.kind = kind
        self.missing = tuple(sorted(missing))
        self.extra = tuple(sorted(extra))
        parts = []
        if self.missing:
            parts.append(f"the domain names {', '.join(self.missing)} but no {kind} is registered")
        if self.extra:
            parts.append(f"{kind}s registered for {', '.join(self.extra)}, which the domain does not name")
        super().__init__("; ".join(parts))


class PlanValidationError(UnfastenError):
    """A plan that failed validation; it is never dispatched."""


class BackendError(UnfastenError):
    """The robot backend failed to carry out a command."""


class SafetyLimitError(UnfastenError):
    """A command would exceed a configured force or torque limit."""


class ProtectiveStopError(SafetyLimitError):
    """The controller stopped a motion that breached a protective limit; ``stop`` says how."""

    def __init__(self, stop: ProtectiveStop) -> None:
        super().__init__(stop.describe())
        self.stop = stop

    def __reduce__(self) -> tuple[type[ProtectiveStopError], tuple[ProtectiveStop]]:
        return (type(self), (self.stop,))


class StalledRunError(UnfastenError):
    """A run that cannot go on: the only plan left repeats an action whose tries are all spent.

    The last resort failing is the usual cause: a hand-over whose every move the controller stops
    (the tool wedged against the work). The run ends failed, with the action and its last outcome.
    """


class RecordError(UnfastenError):
    """A run record (the evidence beside a trace) that cannot be read; says where and what is wrong."""


class TemplateMissError(UnfastenError):
    """A plan request allowed only cached templates and needed one that is not cached yet."""


class PlanningLimitError(UnfastenError):
    """A solve that reached its hard deadline or memory cap; its worker was killed.

    ``limit`` is ``"time"`` or ``"memory"``; ``phase`` is what the worker was doing (parsing,
    grounding, solving with an engine, validating, explaining).
    """

    def __init__(self, limit: str, phase: str, message: str) -> None:
        self.limit = limit
        self.phase = phase
        super().__init__(message)


class CampaignError(UnfastenError):
    """A campaign that cannot start or go on: a store it cannot open, a Ray cluster it cannot reach."""


class BenchError(UnfastenError):
    """A bench that cannot start: a database server it cannot reach, a database it cannot name."""


class RequestRefusedError(UnfastenError):
    """The service refuses a request about its runs (the request was well formed)."""


class NotFoundError(RequestRefusedError):
    """No run, step or telemetry by that name."""


class UnauthorizedError(RequestRefusedError):
    """A mutating request without the configured API key."""


class RunEndedError(RequestRefusedError):
    """The run already ended: it takes no more steps and cannot be cancelled."""


class CapacityError(RequestRefusedError):
    """Every run slot is taken; the request may be sent again later."""


class PlannerBusyError(RequestRefusedError):
    """Every planner worker is busy and the wait queue is full; the request may be sent again later."""


class TooLargeError(RequestRefusedError):
    """A request body above the configured size (refused before it is read whole)."""


def check_registry(kind: str, registered: Iterable[str], declared: Iterable[str]) -> None:
    """Raise :class:`RegistryMismatchError` unless ``registered`` names exactly what ``declared`` does."""
    have, want = set(registered), set(declared)
    if have != want:
        raise RegistryMismatchError(kind, want - have, have - want)


def lookup(registry: Mapping[str, T], name: str, kind: str) -> T:
    """Return ``registry[name]`` or raise :class:`UnknownNameError` with suggestions."""
    try:
        return registry[name]
    except KeyError:
        raise UnknownNameError(kind, name, registry) from None


class RateLimitedError(RequestRefusedError):
    """A client sent more requests than its rate allows; ``retry_after`` is the seconds until one is."""

    def __init__(self, retry_after: float, message: str) -> None:
        self.retry_after = retry_after
        super().__init__(message)
