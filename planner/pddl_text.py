"""User PDDL text read into a unified-planning problem, with errors that say where and what.

unified-planning's reader fails on some well-formed PDDL with a message that points at the
wrong place (``:derived``, ``either`` types) or reads it into a problem no engine takes (a
metric on ``total-time``, alone or compound). Those are recognised on the raw text first and named as
:class:`~domain.errors.UnsupportedPddlError`; everything else the reader rejects becomes a
:class:`~domain.errors.PddlError` with source, line, column and what was expected.
"""

from __future__ import annotations

import hashlib
import re
import warnings
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyparsing
import unified_planning.model as up_model
from unified_planning.exceptions import UPException, UPUnsupportedProblemTypeError
from unified_planning.io import PDDLReader
from unified_planning.io.utils import parse_string

from domain.errors import PddlError, UnsupportedPddlError

# The requirement flags unified-planning 1.3's grammar accepts (pddl_reader.PDDLGrammar).
READABLE_REQUIREMENTS = frozenset(
    ":strips :typing :negative-preconditions :disjunctive-preconditions :equality "
    ":existential-preconditions :universal-preconditions :quantified-preconditions "
    ":conditional-effects :fluents :numeric-fluents :adl :durative-actions :duration-inequalities "
    ":timed-initial-literals :timed-initial-effects :action-costs :hierarchy :method-preconditions "
    ":constraints :contingent :preferences :time :continuous-effects".split()
)

_COMMENT = re.compile(r";[^\n]*")
_REQUIREMENTS = re.compile(r"\(\s*:requirements\b([^()]*)\)")
_LOCATION = re.compile(r"line:?\s*(\d+),\s*col:?\s*(\d+)", re.IGNORECASE)
_TRAILER = re.compile(r"[\s.,;:]*(?:error\s+)?(?:from)?[\s.,;:]*$", re.IGNORECASE)


@dataclass(frozen=True)
class UnreadableConstruct:
    """A PDDL construct unified-planning cannot read, found by a pattern on comment-free text."""

    requirement: str
    pattern: re.Pattern[str]
    why: str


UNREADABLE: tuple[UnreadableConstruct, ...] = (
    UnreadableConstruct(
        ":derived-predicates",
        re.compile(r"\(\s*:derived\b"),
        "derived predicates (:derived) are not read by unified-planning",
    ),
    UnreadableConstruct(
        "either types",
        re.compile(r"\(\s*either\b"),
        "union types (either ...) are not read by unified-planning",
    ),
    UnreadableConstruct(
        "total-time metric",
        # (total-time) anywhere in the metric, alone or in a compound such as
        # (+ (* 2 (total-time)) (total-cost)); the metric section holds no further colon
        re.compile(r"\(\s*:metric\s+(?:minimize|maximize)\b[^:]*?\(\s*total-time\s*\)"),
        "a metric on total-time (makespan), alone or in a compound expression, is not supported "
        "by any installed engine",
    ),
    UnreadableConstruct(
        ":preferences",
        re.compile(r"\(\s*preference\b"),
        "preferences are not read by unified-planning",
    ),
    UnreadableConstruct(
        ":constraints",
        re.compile(r"\(\s*:constraints\b"),
        "state-trajectory constraints (:constraints) are not read by unified-planning",
    ),
)

# What the reader meant, for its terse semantic messages.
_EXPECTATIONS: tuple[tuple[str, str], ...] = (
    ("found invalid expression", "a declared predicate, function, object, constant or parameter"),
    ("undefined variable's type", "a declared type"),
    ("is declared more than once", "each name declared once"),
    ("missing goal", "a (:goal ...) section"),
)


class ParsedDomains:
    """Parsed domain texts by content hash (least recently used out), for one process.

    unified-planning's reader spends most of a small request in pyparsing's pass over the
    domain; a service sees the same domain again and again. The cache keeps that pass's
    result (pyparsing ``ParseResults``, plain data) and builds each problem from it afresh, as
    ``PDDLReader.parse_problem_string`` does; its one reader is reused, so a ParsedDomains
    serves one thread (a solve worker has one).
    """

    def __init__(self, size: int = 16) -> None:
        self.size = size
        self._parsed: OrderedDict[str, Any] = OrderedDict()
        self.hits = 0
        self._reader: PDDLReader | None = None  # its pyparsing grammar takes ~10 ms to build

    def parse(self, domain_text: str, problem_text: str) -> up_model.Problem:
        """Return the problem of ``domain_text`` and ``problem_text``; the reader's errors pass."""
        if self._reader is None:
            self._reader = PDDLReader()
        reader = self._reader
        reader._totalcost = None  # the one thing a reader keeps of the problem it read last
        domain = domain_text.replace("\t", " ").lower()
        key = hashlib.sha256(domain.encode()).hexdigest()
        parsed = self._parsed.get(key)
        if parsed is None:
            parsed = parse_string(reader._pp_domain, domain, parse_all=True)
            self._parsed[key] = parsed
            if len(self._parsed) > self.size:
                self._parsed.popitem(last=False)
        else:
            self.hits += 1
            self._parsed.move_to_end(key)
        problem = problem_text.replace("\t", " ").lower()
        problem_parsed = parse_string(reader._pp_problem, problem, parse_all=True)
        return reader._parse_problem(parsed, domain, problem_parsed, problem)


def read_pddl(
    domain_text: str,
    problem_text: str,
    domain_source: str = "domain.pddl",
    problem_source: str = "problem.pddl",
    domains: ParsedDomains | None = None,
) -> up_model.Problem:
    """Read a PDDL domain and problem; raise PddlError or UnsupportedPddlError naming the fault.

    With ``domains`` a domain read before is not parsed again.
    """
    check_readable(domain_text, domain_source)
    check_readable(problem_text, problem_source)
    try:
        if domains is not None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                return domains.parse(domain_text, problem_text)
        return _parse(domain_text, problem_text)
    except Exception as error:  # the reader raises many types; each becomes a PddlError below
        raise _translate(error, domain_text, domain_source, problem_source) from None


def read_pddl_files(domain_path: Path, problem_path: Path) -> up_model.Problem:
    """Read a PDDL domain and problem from files, naming the files in errors."""
    return read_pddl(
        domain_path.read_text(encoding="utf-8-sig"),
        problem_path.read_text(encoding="utf-8-sig"),
        domain_source=str(domain_path),
        problem_source=str(problem_path),
    )


def check_readable(text: str, source: str) -> None:
    """Raise UnsupportedPddlError for constructs unified-planning cannot read at all."""
    bare = mask_comments(text).lower()
    for construct in UNREADABLE:
        match = construct.pattern.search(bare)
        if match is not None:
            line, column = position(bare, match.start())
            raise UnsupportedPddlError(construct.requirement, f"{source}:{line}:{column}: {construct.why}")
    for match in _REQUIREMENTS.finditer(bare):
        for flag in match.group(1).split():
            if flag not in READABLE_REQUIREMENTS:
                line, column = position(bare, match.start(1) + match.group(1).index(flag))
                raise UnsupportedPddlError(
                    flag, f"{source}:{line}:{column}: requirement {flag} is not supported"
                )


def mask_comments(text: str) -> str:
    """Return ``text`` with ``;`` comments blanked out, keeping every offset in place."""
    return _COMMENT.sub(lambda m: " " * len(m.group(0)), text)


def position(text: str, offset: int) -> tuple[int, int]:
    """Return the 1-based line and column of ``offset`` in ``text``."""
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, column


def _translate(error: Exception, domain_text: str, domain_source: str, problem_source: str) -> Exception:
    """Turn a reader error into a PddlError (or UnsupportedPddlError) with a source and place."""
    if isinstance(error, UPUnsupportedProblemTypeError):
        return UnsupportedPddlError("unsupported problem feature", _first_line(str(error)))
    source = problem_source if _domain_reads(domain_text) else domain_source
    if isinstance(error, pyparsing.ParseBaseException):
        return PddlError(_parse_message(error), source=source, line=error.lineno, column=error.column)
    message = _first_line(str(error)) or type(error).__name__
    found = _LOCATION.search(str(error))
    line, column = (int(found.group(1)), int(found.group(2))) if found else (None, None)
    message = _TRAILER.sub("", _LOCATION.split(message)[0])
    expected = _expectation(message)
    if expected:
        message += f"; expected {expected}"
    if not isinstance(error, SyntaxError | UPException):
        message = f"unified-planning could not read it ({type(error).__name__}): {message}"
    return PddlError(message, source=source, line=line, column=column)


def _parse(domain_text: str, problem_text: str | None) -> up_model.Problem:
    """Run unified-planning's reader; it calls pyparsing's deprecated camelCase API on quantifiers."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return PDDLReader().parse_problem_string(domain_text, problem_text)


def _domain_reads(domain_text: str) -> bool:
    """Return whether the domain alone reads, to tell which text an error is in."""
    try:
        _parse(domain_text, None)
    except Exception:  # any failure means the fault is in the domain
        return False
    return True


def _parse_message(error: pyparsing.ParseBaseException) -> str:
    """Return pyparsing's "Expected X, found Y" without its offsets."""
    found = error.found if hasattr(error, "found") else ""
    expected = str(error.msg)
    if expected.lower().startswith("expected "):
        expected = "expected " + expected[len("expected ") :]
    return f"{expected}, found {found}" if found else expected


def _expectation(message: str) -> str:
    lowered = message.lower()
    return next((what for key, what in _EXPECTATIONS if key in lowered), "")


def _first_line(text: str) -> str:
    return text.strip().splitlines()[0].strip() if text.strip() else ""
