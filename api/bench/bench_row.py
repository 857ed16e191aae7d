"""``BenchRow``: one measurement of any benchmark, with its target and the verdict derived from it."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

Status = Literal["ok", "miss", "info"]


@dataclass(frozen=True)
class BenchRow:
    """One measured value of one case (``target`` is an upper bound unless ``at_least``)."""

    metric: str
    case: str
    value: float
    unit: str
    target: float | None = None
    at_least: bool = False
    detail: str = ""

    @property
    def status(self) -> Status:
        """Return ``ok`` or ``miss`` against the target, ``info`` for a row without one."""
        if self.target is None:
            return "info"
        met = self.value >= self.target if self.at_least else self.value <= self.target
        return "ok" if met else "miss"

    def as_dict(self) -> dict[str, object]:
        """Return the row as JSON-ready values, its status included."""
        return {**asdict(self), "status": self.status}
