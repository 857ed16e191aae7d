"""The PDDL domain of battery-pack unfastening: the source of truth for actions and predicates."""

from __future__ import annotations

from pathlib import Path

DOMAIN_DIR = Path(__file__).resolve().parent
DISASSEMBLY_DOMAIN = DOMAIN_DIR / "disassembly.pddl"


def domain_text(path: Path = DISASSEMBLY_DOMAIN) -> str:
    """Return the text of a domain file shipped with the package."""
    return path.read_text(encoding="utf-8")
