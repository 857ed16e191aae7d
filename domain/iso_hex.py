"""ISO metric hex dimensions (ISO 4032 nuts, ISO 4017 bolts, ISO 261 coarse pitch), in metres.

One table for the simulator (socket and head geometry) and the skills (what they plan with).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from domain.errors import lookup


@dataclass(frozen=True)
class HexSize:
    """One ISO size: across flats s, across corners e, nut height m, head height k, pitch P (m)."""

    name: str
    s: float
    e: float
    m: float
    k: float
    pitch: float

    @property
    def apothem(self) -> float:
        """Return half the width across flats."""
        return self.s / 2.0

    @property
    def side(self) -> float:
        """Return the side length of the regular hexagon, s/√3."""
        return self.s / math.sqrt(3.0)

    @property
    def corner_radius(self) -> float:
        """Return the circumradius of the ideal hexagon, s/√3 (slightly above e/2 of the min table)."""
        return self.side

    @property
    def shank_radius(self) -> float:
        """Return the nominal radius of the thread (M10 -> 5 mm)."""
        return float(self.name[1:]) / 2000.0

    def height(self, kind: str) -> float:
        """Return the hex height of a nut (m) or a screw head (k)."""
        return self.m if kind == "nut" else self.k


_MM = 1e-3
_ROWS = (
    ("M5", 8, 8.79, 4.7, 3.5, 0.8),
    ("M6", 10, 11.05, 5.2, 4.0, 1.0),
    ("M8", 13, 14.38, 6.8, 5.3, 1.25),
    ("M10", 16, 17.77, 8.4, 6.4, 1.5),
    ("M12", 18, 20.03, 10.8, 7.5, 1.75),
    ("M16", 24, 26.75, 14.8, 10.0, 2.0),
    ("M20", 30, 33.53, 18.0, 12.5, 2.5),
)

ISO_SIZES: MappingProxyType[str, HexSize] = MappingProxyType(
    {row[0]: HexSize(row[0], *(v * _MM for v in row[1:])) for row in _ROWS}
)


def hex_size(name: str) -> HexSize:
    """Return the ISO dimensions of ``name`` (e.g. ``"M10"``), with a did-you-mean on typos."""
    return lookup(ISO_SIZES, name, "ISO size")
