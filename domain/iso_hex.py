"""ISO metric hex dimensions (ISO 4032 nuts, ISO 4017 bolts, ISO 261 pitches), in metres.

One table for the simulator (socket and head geometry) and the skills (what they plan with):
M4–M24 with the coarse pitch, and the common fine pitches of ISO 261 a drawing may give instead.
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

    @property
    def socket_radius(self) -> float:
        """Return the outer radius (m) of a 12-point machine socket for this size, an upper bound.

        Of the order of ISO 2725-2's machine (impact) sockets: outer diameter about 1.4·s + 3 mm
        (17 mm for a 10 mm socket, 37 mm for a 24 mm one). What works beside a head keeps this
        far from its axis plus the head's corner radius.
        """
        return (1.4 * self.s + 0.003) / 2

    def height(self, kind: str) -> float:
        """Return the hex height of a nut (m) or a screw head (k)."""
        return self.m if kind == "nut" else self.k


_MM = 1e-3
_ROWS = (
    ("M4", 7, 7.66, 3.2, 2.8, 0.7),
    ("M5", 8, 8.79, 4.7, 3.5, 0.8),
    ("M6", 10, 11.05, 5.2, 4.0, 1.0),
    ("M8", 13, 14.38, 6.8, 5.3, 1.25),
    ("M10", 16, 17.77, 8.4, 6.4, 1.5),
    ("M12", 18, 20.03, 10.8, 7.5, 1.75),
    ("M14", 21, 23.36, 12.8, 8.8, 2.0),
    ("M16", 24, 26.75, 14.8, 10.0, 2.0),
    ("M20", 30, 33.53, 18.0, 12.5, 2.5),
    ("M24", 36, 39.98, 21.5, 15.0, 3.0),
)
#: ISO 261's fine pitches (mm) in common use per size (M8×1, M10×1.25, M12×1.5, …).
FINE_PITCHES_MM: MappingProxyType[str, tuple[float, ...]] = MappingProxyType({
    "M8": (1.0,), "M10": (1.25, 1.0), "M12": (1.5, 1.25), "M14": (1.5,), "M16": (1.5,),
    "M20": (1.5, 2.0), "M24": (2.0,),
})

ISO_SIZES: MappingProxyType[str, HexSize] = MappingProxyType(
    {row[0]: HexSize(row[0], *(v * _MM for v in row[1:])) for row in _ROWS}
)


def hex_size(name: str) -> HexSize:
    """Return the ISO dimensions of ``name`` (e.g. ``"M10"``), with a did-you-mean on typos."""
    return lookup(ISO_SIZES, name, "ISO size")


def thread_pitch(size: str, pitch_mm: float | None = None) -> float:
    """Return the pitch (m) of an ``size`` thread: ``pitch_mm`` if the drawing gives one, else coarse."""
    return hex_size(size).pitch if pitch_mm is None else pitch_mm * _MM


def pitch_problem(size: str, pitch_mm: float) -> str | None:
    """Return why ``pitch_mm`` is no ISO 261 pitch of ``size`` (None: it is one)."""
    coarse = round(hex_size(size).pitch / _MM, 3)
    known = (coarse, *FINE_PITCHES_MM.get(size, ()))
    if any(abs(pitch_mm - p) < 1e-6 for p in known):
        return None
    listed = ", ".join(f"{p:g}" for p in known)
    return f"pitch {pitch_mm:g} mm is no ISO 261 pitch of {size} (coarse or common fine: {listed} mm)"
