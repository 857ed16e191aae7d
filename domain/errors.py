"""The one error root of unfasten and its shallow subclasses.

Faults are exceptions; outcomes are data. The tree::

    UnfastenError                 every fault raised by unfasten
    ├── PddlError                 a PDDL text that cannot be read (file, line, column, expected)
    ├── UnsupportedPddlError      PDDL that no installed engine or compiler can take
    ├── UnknownNameError          a name not in a registry (with a "did you mean" hint)
    ├── ScenarioError             a scenario file with a bad field (file, line, field)
    ├── RegistryMismatchError     registries and the PDDL domain disagree
    ├── PlanValidationError       a plan failed validation (never dispatched)
    ├── BackendError              the robot backend failed (lost connection, sim crash)
    └── SafetyLimitError          a command would exceed a force or torque limit

HTTP mapping of these lives only in ``api/``.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from typing import TypeVar

T = TypeVar("T")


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
        self.name = name
        self.choices = sorted(choices)
        close = difflib.get_close_matches(name, self.choices, n=3, cutoff=0.5)
        hint = f" did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        known = ", ".join(self.choices) if len(self.choices) <= 12 else f"{len(self.choices)} names"
        self.message = f"unknown {kind} {name!r};{hint} (known: {known})"
        super().__init__(self.message)

    def __str__(self) -> str:
        """Return the message without KeyError's quoting."""
        return self.message


class ScenarioError(UnfastenError):
    """A scenario file that does not validate; names file, line and field."""

    def __init__(
        self, message: str, *, source: str = "<scenario>", line: int | None = None, field: str = ""
    ) -> None:
        self.source = source
        self.line = line
        self.field = field
        where = source if line is None else f"{source}:{line}"
        at = f" (field {field})" if field else ""
        super().__init__(f"{where}{at}: {message}")


class RegistryMismatchError(UnfastenError):
    """A registry names something the domain does not, or misses something it does."""


class PlanValidationError(UnfastenError):
    """A plan that failed validation; it is never dispatched."""


class BackendError(UnfastenError):
    """The robot backend failed to carry out a command."""


class SafetyLimitError(UnfastenError):
    """A command would exceed a configured force or torque limit."""


def lookup(registry: Mapping[str, T], name: str, kind: str) -> T:
    """Return ``registry[name]`` or raise :class:`UnknownNameError` with suggestions."""
    try:
        return registry[name]
    except KeyError:
        raise UnknownNameError(kind, name, registry) from None
