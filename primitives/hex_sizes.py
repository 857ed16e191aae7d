"""ISO metric hex dimensions the skills plan with (DESIGN.md table; metres)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from domain.errors import lookup


@dataclass(frozen=True)
class HexDims:
    """Width across flats s, across corners e, nut height m, head height k and pitch P (m)."""

    name: str
    s: float
    e: float
    m: float
    k: float
    pitch: float

    @property
    def side(self) -> float:
        """Return the side length of the regular hexagon, s/√3."""
        return self.s / math.sqrt(3.0)

    @property
    def corner_radius(self) -> float:
        """Return the circumradius s/√3 of the regular hexagon."""
        return self.side

    def height(self, kind: str) -> float:
        """Return the hex height of a nut (m) or a screw head (k)."""
        return self.m if kind == "nut" else self.k


_ROWS = (
    ("M5", 8, 8.79, 4.7, 3.5, 0.8),
    ("M6", 10, 11.05, 5.2, 4.0, 1.0),
    ("M8", 13, 14.38, 6.8, 5.3, 1.25),
    ("M10", 16, 17.77, 8.4, 6.4, 1.5),
    ("M12", 18, 20.03, 10.8, 7.5, 1.75),
    ("M16", 24, 26.75, 14.8, 10.0, 2.0),
    ("M20", 30, 33.53, 18.0, 12.5, 2.5),
)

HEX_SIZES: MappingProxyType[str, HexDims] = MappingProxyType(
    {r[0]: HexDims(r[0], *(v * 1e-3 for v in r[1:])) for r in _ROWS}
)


def hex_dims(size: str) -> HexDims:
    """Return the dimensions of ISO size ``size`` (did-you-mean on typos)."""
    return lookup(HEX_SIZES, size, "ISO size")
