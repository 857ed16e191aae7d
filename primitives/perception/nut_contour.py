"""Nut contour from tactile probe points: Pratt circle, scaled ICP on a hypotrochoid, contact refinement.

Algorithm 2 of the tactile paper first fits a circle to the contact points with
Pratt's method for the centre; the hexagon's orientation comes from registering
the points to a hypotrochoid approximation of a hexagon (eq. 10, a = 6, b = −1,
d = 0.25) by a scaled ICP (eq. 11). The hypotrochoid's corner lobes modulate its
radius by only ±3.5 %, so on a dozen probe points the ICP's orientation is coarse
(and undefined when the probe directions are 30° apart: then every point sits on
a lobe or a flat and sin 6θ vanishes at all of them). :func:`fit_hex_contour`
therefore refines the paper's estimate with the probe's contact model: each point
is the centre of a round finger of known radius touching a regular hexagon, and
the hexagon's centre, flat direction and width across flats are fitted to the
points by least squares. The fit starts from Pratt's circle, not from the drawing's
width, and :func:`identify_nut` names the ISO size of the width it finds: the size is
identified from the touches alone, without a size prior.

A nut's corners are not sharp: ISO 4032 lets the width across corners e lie anywhere from its
e_min to the sharp hexagon's s·2/√3 (M6: 11.05 to 11.55 mm). A corner rounded with radius ρ
sits ρ·(2/√3 − 1) inside the sharp one, and a round finger of radius r touching such a hexagon
stays on the outline of the sharp hexagon of apothem a − ρ grown by r + ρ. With the rounding
left out, the touches near corners come in short by up to that 0.155·ρ and, on a small nut
(where the corners fill more of the outline), the fit turns the hexagon by several degrees to
absorb them; the fit therefore models the rounding (:data:`CORNER_ROUNDING`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from domain.iso_hex import ISO_SIZES, HexSize

FloatArray = NDArray[np.float64]
SECTOR = math.pi / 3  # the hexagon's symmetry
OUTLIER = 0.0005  # m off the fitted contour: a point that touched something else (a neighbour, a burr)
STD_FLOOR = 0.00005  # m, the stage's repeatability: no fit is better than the points it is made of
PARAMETERS = 4  # centre (2), flat direction, apothem
# m, the corners' rounding radius: 1 mm takes 0.31 mm off e, inside ISO 4032's e_min–s·2/√3 band
# for every size from M5 on (M5: e 8.93 mm against 8.79–9.24); the simulated nut's hull is
# rounded the same way (sim/shape_cache.py, HULL_MARGIN)
CORNER_ROUNDING = 0.001
# the finger centres of touches spread round a regular hexagon lie between a + r and a·2/√3 + r from
# its centre: their mean radius is about a·(1 + 2/√3)/2 + r
MEAN_RADIUS_PER_APOTHEM = (1.0 + 2.0 / math.sqrt(3.0)) / 2.0


@dataclass(frozen=True)
class ContourFit:
    """A regular hexagon fitted to finger contacts: where it is, how it is turned, how big it is."""

    centre: FloatArray  # (2,) m, in the probe plane
    yaw: float  # rad, direction of a flat's outward normal, in [-π/6, π/6)
    apothem: float  # m, half the width across flats
    rms: float  # m, residual of the inlier contacts
    centre_std: float  # m, 1-σ of the centre from the fit's covariance
    inliers: int
    contacts: int


def pratt_circle(points: FloatArray) -> tuple[FloatArray, float]:
    """Return the (centre, radius) of the algebraic circle fit of Pratt (1987) to (N, 2) points."""
    centre0 = points.mean(axis=0)
    x, y = (points - centre0).T
    z = x * x + y * y
    data = np.column_stack([z, x, y, np.ones_like(x)])
    moments = data.T @ data / len(points)
    constraint = np.array([[0, 0, 0, -2.0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [-2.0, 0, 0, 0]])
    values, vectors = np.linalg.eig(np.linalg.solve(constraint, moments))
    values = np.real(values)
    candidates = [i for i in range(4) if values[i] > -1e-12]
    best = min(candidates, key=lambda i: values[i]) if candidates else int(np.argmin(np.abs(values)))
    a, b, c, d = np.real(vectors[:, best])
    centre = np.array([-b / (2 * a), -c / (2 * a)])
    radius = math.sqrt(max((b * b + c * c - 4 * a * d) / (4 * a * a), 0.0))
    return centre + centre0, radius


def hypotrochoid(samples: int, a: float = 6.0, b: float = -1.0, d: float = 0.25) -> FloatArray:
    """Return ``samples`` points of the hexagon-like hypotrochoid of eq. 10, unit mean radius."""
    phi = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    x = (a - b) * np.cos(phi) + d * np.cos((a - b) / b * phi)
    y = (a - b) * np.sin(phi) - d * np.sin((a - b) / b * phi)
    return np.column_stack([x, y]) / (a - b)


def scaled_icp(
    points: FloatArray, model: FloatArray, iterations: int = 30
) -> tuple[float, float, FloatArray]:
    """Register ``points`` onto ``model`` with rotation, scale and translation (eq. 11).

    Returns (rotation angle of the model onto the points, scale, translation).
    """
    best: tuple[float, float, float, FloatArray] | None = None
    centre = points.mean(axis=0)
    for start in np.linspace(0, math.pi / 3, 6, endpoint=False):
        angle, scale, shift = start, float(np.mean(np.linalg.norm(points - centre, axis=1))), centre.copy()
        for _ in range(iterations):
            rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
            placed = (model * scale) @ rot.T + shift
            nearest = placed[np.argmin(((points[:, None, :] - placed[None, :, :]) ** 2).sum(-1), axis=1)]
            source = (nearest - shift) @ rot / scale  # the matched model points, model frame
            angle, scale, shift = _similarity(source, points)
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        placed = (model * scale) @ rot.T + shift
        error = float(np.mean(np.min(((points[:, None, :] - placed[None, :, :]) ** 2).sum(-1), axis=1)))
        if best is None or error < best[0]:
            best = (error, angle, scale, shift)
    assert best is not None
    return best[1], best[2], best[3]


def _similarity(source: FloatArray, target: FloatArray) -> tuple[float, float, FloatArray]:
    """Return the 2D similarity (angle, scale, shift) taking ``source`` onto ``target`` (Umeyama)."""
    ms, mt = source.mean(axis=0), target.mean(axis=0)
    s, t = source - ms, target - mt
    cov = t.T @ s / len(source)
    u, sig, vt = np.linalg.svd(cov)
    sign = np.diag([1.0, np.sign(np.linalg.det(u @ vt))])
    rot = u @ sign @ vt
    var = float((s**2).sum() / len(source))
    scale = float(np.trace(np.diag(sig) @ sign) / var) if var > 0 else 1.0
    shift = mt - scale * rot @ ms
    return math.atan2(rot[1, 0], rot[0, 0]), scale, shift


def hex_distance(points: FloatArray, apothem: float, yaw: float) -> FloatArray:
    """Return the signed distance (m) of (N, 2) points from a regular hexagon centred at the origin.

    ``yaw`` is the direction of a flat's outward normal. Outside the distance is exact (to a flat
    or a corner); inside it is the distance to the nearest flat, negative.
    """
    phi = np.arctan2(points[:, 1], points[:, 0]) - yaw
    sector = (phi + SECTOR / 2) % SECTOR - SECTOR / 2  # angle from the nearest flat's normal
    rho = np.linalg.norm(points, axis=1)
    x, y = rho * np.cos(sector), np.abs(rho * np.sin(sector))
    over = np.maximum(y - apothem * math.tan(SECTOR / 2), 0.0)  # beyond the flat's end: a corner is nearest
    dx = x - apothem
    return np.asarray(np.where(over > 0.0, np.hypot(dx, over), dx), dtype=np.float64)


def fit_hex_contour(
    centres: FloatArray, finger_radius: float, apothem: float | None = None,
    rounding: float = CORNER_ROUNDING,
) -> ContourFit:
    """Fit a hexagon to the (N, 2) centres of a round finger of ``finger_radius`` stopped on its flanks.

    Pratt's circle and the scaled ICP (Algorithm 2, steps 1–4) start the fit; least squares on the
    contact model (each centre lies ``finger_radius`` from the hexagon) refines centre, flat
    direction and apothem, from several starting directions (the cost has a minimum every 60°
    only at the truth, but shallow ones between). Contacts more than :data:`OUTLIER` off the
    first fit are dropped once, while enough remain. The apothem starts from Pratt's radius
    unless ``apothem`` is given (no size prior is needed). ``rounding`` is the corners' radius:
    the fit runs on the sharp hexagon ``rounding`` smaller, touched by a finger ``rounding`` larger.
    """
    centre0, radius0 = pratt_circle(centres)
    finger_radius += rounding
    if apothem is None:
        apothem = max(radius0 - finger_radius, 1e-4) / MEAN_RADIUS_PER_APOTHEM + rounding
    apothem -= rounding
    corner, _, _ = scaled_icp(centres - centre0, hypotrochoid(72))
    starts = [corner + SECTOR / 2, *np.linspace(0.0, SECTOR, 6, endpoint=False)]
    keep = np.ones(len(centres), dtype=bool)
    params = _best_fit(centres, finger_radius, centre0, apothem, starts)
    residual = _residual(params, centres, finger_radius)
    outliers = np.abs(residual) > OUTLIER
    if outliers.any() and len(centres) > PARAMETERS + 2:
        # on few contacts one stray point drags the whole fit, so that the points off it are not
        # the stray one: refit without each point in turn and keep the fit that leaves out the worst
        keep = _without_worst(centres, finger_radius, params, starts)
        params = _best_fit(centres[keep], finger_radius, params[:2], params[3], starts)
        outliers = np.abs(_residual(params, centres, finger_radius)) > OUTLIER
        if len(centres) - int(outliers.sum()) >= PARAMETERS + 2:
            keep = ~outliers
            params = _best_fit(centres[keep], finger_radius, params[:2], params[3], [params[2]])
    return _contour(params, centres[keep], finger_radius, len(centres), rounding)


def _without_worst(
    centres: FloatArray, finger_radius: float, params: FloatArray, starts: list[float]
) -> NDArray[np.bool_]:
    """Return the mask that leaves out the one contact whose removal fits the rest best."""
    best: tuple[float, NDArray[np.bool_]] | None = None
    for i in range(len(centres)):
        keep = np.ones(len(centres), dtype=bool)
        keep[i] = False
        fitted = _best_fit(centres[keep], finger_radius, params[:2], params[3], [params[2], *starts[:1]])
        cost = float(np.sum(_residual(fitted, centres[keep], finger_radius) ** 2))
        if best is None or cost < best[0]:
            best = (cost, keep)
    assert best is not None
    return best[1]


def identify_nut(width: float, tolerance: float) -> HexSize | None:
    """Return the ISO size whose width across flats is nearest ``width`` (m), if within ``tolerance``."""
    nearest = min(ISO_SIZES.values(), key=lambda size: abs(size.s - width))
    return nearest if abs(nearest.s - width) <= tolerance else None


def _residual(params: FloatArray, centres: FloatArray, finger_radius: float) -> FloatArray:
    cx, cy, yaw, apothem = params
    return hex_distance(centres - np.array([cx, cy]), apothem, yaw) - finger_radius


def _best_fit(
    centres: FloatArray, finger_radius: float, centre: FloatArray, apothem: float, yaws: list[float]
) -> FloatArray:
    """Return the least-squares (cx, cy, yaw, apothem) with the lowest cost over the starting yaws."""
    best: tuple[float, FloatArray] | None = None
    low, high = [-np.inf, -np.inf, -np.inf, 0.5 * apothem], [np.inf, np.inf, np.inf, 1.5 * apothem]
    for yaw in yaws:
        start = np.array([centre[0], centre[1], yaw, apothem])
        start[3] = float(np.clip(start[3], low[3] * 1.001, high[3] * 0.999))
        result = least_squares(_residual, start, args=(centres, finger_radius), bounds=(low, high))
        if best is None or result.cost < best[0]:
            best = (float(result.cost), np.asarray(result.x, dtype=np.float64))
    assert best is not None
    return best[1]


def _contour(
    params: FloatArray, centres: FloatArray, finger_radius: float, contacts: int, rounding: float
) -> ContourFit:
    """Return the fit with its residual and the centre's 1-σ from the Gauss–Newton covariance.

    The fit ran on the sharp hexagon inside the rounded one: the nut's apothem is ``rounding`` more.
    """
    residual = _residual(params, centres, finger_radius)
    n = len(centres)
    rms = float(np.sqrt(np.mean(residual**2)))
    std = math.inf
    if n > PARAMETERS:
        jac = _jacobian(params, centres, finger_radius)
        sigma2 = float(residual @ residual) / (n - PARAMETERS)
        try:
            cov = np.linalg.inv(jac.T @ jac) * max(sigma2, STD_FLOOR**2)
            std = max(math.sqrt(max(0.5 * (cov[0, 0] + cov[1, 1]), 0.0)), STD_FLOOR)
        except np.linalg.LinAlgError:
            std = math.inf
    yaw = (float(params[2]) + SECTOR / 2) % SECTOR - SECTOR / 2
    apothem = float(params[3]) + rounding
    return ContourFit(np.asarray(params[:2], dtype=np.float64), yaw, apothem, rms, std, n, contacts)


def _jacobian(
    params: FloatArray, centres: FloatArray, finger_radius: float, step: float = 1e-7
) -> FloatArray:
    """Return the residual's Jacobian by central differences."""
    columns = []
    for i in range(PARAMETERS):
        delta = np.zeros(PARAMETERS)
        delta[i] = step
        up = _residual(params + delta, centres, finger_radius)
        down = _residual(params - delta, centres, finger_radius)
        columns.append((up - down) / (2 * step))
    return np.column_stack(columns)
