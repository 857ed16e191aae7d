"""Why a fastener was handed over, read from its reason: the phase that failed and the cause.

The phases are those of Table 2 of the tactile paper ("Nut Unfastening by Robotic Surface
Exploration"), which counts explore and unfasten failures with their cause; the nut-runner adds a
grasp phase (mate, insert, probe and their retries engage the socket, as the gripper's grasp does).
``reported_class`` is the fault the hand-over claims, for the confusion matrix against the truth.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

EXPLORE, GRASP, UNFASTEN, OTHER = "explore", "grasp", "unfasten", "other"
PHASE_OF_ACTION = {
    "locate": EXPLORE,
    "push": EXPLORE,
    "search": EXPLORE,
    "explore": EXPLORE,
    "mate": GRASP,
    "insert": GRASP,
    "probe": GRASP,
    "fumble": GRASP,
    "re-insert": GRASP,
    "grasp": GRASP,
    "unfasten": UNFASTEN,
    "deposit": UNFASTEN,
    "change-tool": OTHER,
    "retract": OTHER,
    "withdraw": EXPLORE,
    "release": UNFASTEN,
    "hand-over": OTHER,
}
REPORTED_CLASSES = (
    "removed",
    "seized",
    "stripped",
    "cross-threaded",
    "unreachable",
    "budget-exhausted",
    "no-plan",
    "safety-limit",
    "pending",
    "other",
)
_THREAD_FAULTS = ("seized", "stripped", "cross-threaded")
_TRIED = re.compile(r"^(?P<action>[\w-]+) tried (?P<n>\d+) times on ")
_LOOP = re.compile(r"^loop: (?P<action>[\w-]+) on ")
_STOPPED = re.compile(r"^(?P<action>[\w-]+) stopped: ")


@dataclass(frozen=True)
class FailureCause:
    """A hand-over's phase (explore, grasp, unfasten, other), cause, and the fault it reports."""

    phase: str
    cause: str
    reported_class: str


def failure_cause(reason: str) -> FailureCause:
    """Return the phase, cause and reported fault of a hand-over reason."""
    for fault in _THREAD_FAULTS:
        if reason.startswith(f"{fault}:"):
            return FailureCause(UNFASTEN, f"{fault} thread", fault)
    if " head seen within " in reason:
        return FailureCause(EXPLORE, "head not found where the drawing puts it", "unreachable")
    if reason.startswith("deposit:"):
        return FailureCause(UNFASTEN, "part lost before the bin", "unreachable")
    if match := _TRIED.match(reason):
        action = match["action"]
        return FailureCause(_phase(action), f"{action} failed {match['n']} times", "budget-exhausted")
    if match := _LOOP.match(reason):
        action = match["action"]
        return FailureCause(_phase(action), f"{action} repeated from the same state", "budget-exhausted")
    if " used its budget of " in reason:
        return FailureCause(OTHER, "action budget spent", "budget-exhausted")
    if match := _STOPPED.match(reason):
        action = match["action"]
        return FailureCause(_phase(action), f"{action} stopped at a safety limit", "safety-limit")
    if "no plan" in reason or "unsolvable" in reason or reason.startswith("template"):
        return FailureCause(OTHER, "no plan", "no-plan")
    return FailureCause(OTHER, reason.split(":")[0][:60] or "no reason given", "other")


def reported_class(outcome: str, reason: str) -> str:
    """Return what the loop reported of a fastener: removed, pending, or the claimed fault."""
    if outcome in ("removed", "pending"):
        return outcome
    return failure_cause(reason).reported_class


def _phase(action: str) -> str:
    return PHASE_OF_ACTION.get(action, OTHER)
