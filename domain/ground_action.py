"""A PDDL action applied to objects: what plans are made of and what the loop dispatches."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GroundAction:
    """An action applied to objects: ``GroundAction("mate", ("s1",))``."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"({' '.join((self.name, *self.args))})"

    @classmethod
    def parse(cls, text: str) -> GroundAction:
        """Parse ``"(mate s1)"`` or ``"mate(s1)"``."""
        cleaned = text.replace("(", " ").replace(")", " ").replace(",", " ").split()
        if not cleaned:
            raise ValueError(f"empty action {text!r}")
        return cls(cleaned[0], tuple(cleaned[1:]))
