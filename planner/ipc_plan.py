"""Plans in the IPC plan-file format: one ``(action args)`` line per step and a cost comment.

This is the format Fast Downward writes to ``sas_plan`` and VAL reads (IPC 2008 onwards):
lower-case ground actions in parentheses, then ``; cost = N (unit cost)`` for plans whose
actions all cost one, or ``(general cost)`` when a metric sets the cost.
"""

from __future__ import annotations

from collections.abc import Sequence

from domain.ground_action import GroundAction


def ipc_plan_text(plan: Sequence[GroundAction], cost: int | float | None = None) -> str:
    """Return ``plan`` as an IPC plan file; ``cost`` given means a general (metric) cost."""
    lines = [str(step).lower() for step in plan]
    if cost is None:
        lines.append(f"; cost = {len(plan)} (unit cost)")
    else:
        lines.append(f"; cost = {cost} (general cost)")
    return "\n".join(lines) + "\n"
