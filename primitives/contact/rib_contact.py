"""Where the head is, from where the socket's ribs met its flanks (search's lateral bumps).

Eq. 12 of the neurosymbolic paper takes the head centre from one lateral contact,
t_S − (r_S + r_B)·t_F. Its error is (r_S + r_B) times the error of the force
direction t_F, and friction on the sliding sleeve turns t_F by up to ~30°: 5–8 mm
on an M10–M12 (the paper's Fig. 8(b) shows the same scatter). Where the sleeve
was when it met the head is measured far better than which way the force points.

At a contact one of the socket's 12 ribs (sim/shape_cache.py: circles of radius
r_rib on a ring of radius ρ, at 15° + k·30° from the socket's x axis) touches the
head's hexagon. For a candidate centre B the gap of a contact with the sleeve at c
and the socket turned to ψ is

    g(B) = min_k d_hex(c + ρ·u(ψ + 15° + k·30°) − B) − r_rib,

d_hex the signed distance to the hexagon of the located yaw. Above the ribs the
socket's end plate (a disc reaching past them) is its widest part; where the
plate stood at the head's height the gap is the smaller of the ribs' and the
plate's, d_hex(c − B) − r_plate. With contacts from
two or more sides, the centre is the least-squares zero of the gaps, started from
eq. 12's estimate. Planar coordinates are the fastener frame's
(``domain.frames.frame_from_normal``), where the socket's yaw is the tool's yaw
plus the spindle angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

FloatArray = NDArray[np.float64]
RIB_ANGLES = np.radians(15.0 + 30.0 * np.arange(12))
SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True)
class RibContact:
    """One lateral contact in the fastener's plane: sleeve centre (m) and socket yaw (rad)."""

    sleeve: FloatArray
    socket_yaw: float
    ribs: bool = True  # whether the ribs stood at the head's height
    plate: bool = False  # whether the end plate did


@dataclass(frozen=True)
class SocketProfile:
    """The 12-point socket's cross-section and the head's hexagon it meets."""

    ring: float  # radius of the ribs' centres
    rib: float  # rib radius
    apothem: float  # head's half width across flats
    corner_yaw: float  # direction of a corner of the head (rad)
    plate: float = 0.0  # radius of the end plate


def hex_distance(points: FloatArray, apothem: float, corner_yaw: float) -> FloatArray:
    """Return the signed distance (m) of 2-D ``points`` (N, 2) to a hexagon centred at the origin.

    The hexagon has half width ``apothem`` across flats and a corner at ``corner_yaw``.
    """
    c, s = math.cos(corner_yaw), math.sin(corner_yaw)
    x = np.abs(c * points[:, 0] + s * points[:, 1])  # corner along +x
    y = np.abs(-s * points[:, 0] + c * points[:, 1])
    # fold into the sector of the flat whose normal points along +y, then measure to that flat
    kx, ky = -SQRT3 / 2, 0.5
    fold = 2 * np.minimum(kx * x + ky * y, 0.0)
    x, y = x - fold * kx, y - fold * ky
    half = apothem / SQRT3  # half the side length
    dx = x - np.clip(x, -half, half)
    dy = y - apothem
    return np.asarray(np.hypot(dx, dy) * np.sign(dy), dtype=np.float64)


def gap(centre: FloatArray, contact: RibContact, profile: SocketProfile) -> float:
    """Return the gap (m) between the socket and the hexagon centred at ``centre``; 0 at contact."""
    gaps = []
    if contact.ribs or not contact.plate:
        angles = contact.socket_yaw + RIB_ANGLES
        ribs = contact.sleeve + profile.ring * np.column_stack([np.cos(angles), np.sin(angles)])
        nearest = float(np.min(hex_distance(ribs - centre, profile.apothem, profile.corner_yaw)))
        gaps.append(nearest - profile.rib)
    if contact.plate:
        axis = np.asarray([contact.sleeve - centre], dtype=np.float64)
        gaps.append(float(hex_distance(axis, profile.apothem, profile.corner_yaw)[0]) - profile.plate)
    return min(gaps)


def fit_centre(contacts: list[RibContact], profile: SocketProfile, initial: FloatArray) -> FloatArray:
    """Return the head centre that puts every contact at zero gap, from ``initial`` (least squares)."""
    result = least_squares(
        lambda b: [gap(b, c, profile) for c in contacts],
        np.asarray(initial, dtype=np.float64),
        diff_step=1e-4,
        x_scale=0.001,
    )
    return np.asarray(result.x, dtype=np.float64)


def residual(centre: FloatArray, contacts: list[RibContact], profile: SocketProfile) -> float:
    """Return the largest absolute gap (m) of ``contacts`` for the head at ``centre``."""
    return max(abs(gap(centre, c, profile)) for c in contacts)
