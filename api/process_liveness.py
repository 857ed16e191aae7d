"""Whether a process is alive, counting a zombie (ended, not yet reaped by its parent) as dead.

``kill(pid, 0)`` succeeds on a zombie: the kernel keeps its process-table entry until the parent
waits for it, which after a SIGKILL may take a second or more. The state letter in
``/proc/PID/stat`` tells a zombie (``Z``) or a dying process (``X``) apart (proc(5)); without a
procfs (macOS) the answer falls back on ``kill(pid, 0)`` alone.
"""

from __future__ import annotations

import os
from pathlib import Path

PROC = Path("/proc")
DEAD_STATES = frozenset("ZXx")


def alive(pid: int) -> bool:
    """Return whether process ``pid`` exists and has not ended."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # it exists, as another user's process
    state = process_state(pid)
    return state is None or state not in DEAD_STATES


def process_state(pid: int) -> str | None:
    """Return the state letter of ``pid`` (R, S, D, Z, …), '' if it is gone, None without a procfs."""
    if not (PROC / "self").is_dir():
        return None
    try:
        stat = (PROC / str(pid) / "stat").read_text(encoding="ascii", errors="replace")
    except FileNotFoundError:
        return ""  # reaped between the kill and the read
    except OSError:
        return None
    # "PID (COMM) STATE …": COMM may hold spaces and parentheses, so split after the last ")"
    rest = stat[stat.rfind(")") + 1 :].split()
    return rest[0] if rest else None
