"""Condition drift: packs lit, sensed, coloured, cluttered and rubbed away from the nominal cell.

The shipped perception models were trained under the renderer's default light with image-level
augmentation (gain 0.5–1.5, tint ±15 %, gamma 0.7–1.4), depth sub-pixel noise 0.5–3× and a depth
bias of 0–1.5 % (their cards in ``predicates/weights/``), on a few cover colours, and the contact
models at the nominal friction and force noise. A drift ``level`` in [0, 1] moves each condition
from its nominal value by ``level`` × a change drawn once per pack, so level 0 is the nominal pack
(and draws nothing) and a pack at a higher level lies further along the same direction:

- light: direction turned up to ±180° in azimuth and −45…+28° in elevation (stays 15–88° above the
  horizon), colour tinted down to 0.7 per channel, ambient 0.35–0.85 (nominal 0.6), diffuse ×½…×2,
  specular 0.05–0.3; shading changes the image augmentation never made;
- depth noise: sub-pixel and bias ×1.5…×3 (bias up to 3 %, twice the trained range);
- force noise: wrist force and torque ×1…×1.5;
- cover colours: towards a drawn colour (brightest channel 0.35–0.85), not only the blue-greys;
- clutter: the share of top-cover heads under a cable or foam block from the recipe's towards 0.45;
- friction: covers 0.25–0.8 (nominal 0.5), heads 0.2–0.6 (0.4), obstacles 0.35–1.0 (0.6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.pack import COVER_FRICTION, OBSTACLE_FRICTION
from sim.scenario import Cover, Friction, Lighting, NoiseSpec
from sim.thread_model import HEAD_FRICTION

NOMINAL_LIGHT = Lighting()
_NOMINAL_DIRECTION = np.asarray(NOMINAL_LIGHT.direction) / np.linalg.norm(NOMINAL_LIGHT.direction)
NOMINAL_AZIMUTH = math.atan2(_NOMINAL_DIRECTION[1], _NOMINAL_DIRECTION[0])
NOMINAL_ELEVATION = math.asin(_NOMINAL_DIRECTION[2])  # 59.7°
ELEVATION_TURN = (math.radians(-45.0), math.radians(28.0))
LIGHT_TINT = 0.3  # largest drop of one light channel
AMBIENT_SHIFT = (-0.25, 0.25)
DIFFUSE_OCTAVES = 1.0  # ×2^±1
SPECULAR_RISE = 0.25
DEPTH_NOISE_RISE = (0.5, 2.0)  # ×(1 + level·U) of sub-pixel noise and bias
FORCE_NOISE_RISE = 0.5
COVER_BRIGHTNESS = (0.35, 0.85)  # a drawn cover colour's brightest channel
COVER_SATURATION = 0.3  # the other channels at least this share of the brightest
FULL_OBSTACLE_SHARE = 0.45
FRICTION_RANGES = {  # (nominal, range drawn at level 1)
    "covers": (COVER_FRICTION, (0.25, 0.8)),
    "heads": (HEAD_FRICTION, (0.2, 0.6)),
    "obstacles": (OBSTACLE_FRICTION, (0.35, 1.0)),
}


@dataclass(frozen=True)
class DriftedConditions:
    """The conditions of one pack at one drift level."""

    level: float
    lighting: Lighting
    noise: NoiseSpec
    friction: Friction
    covers: tuple[Cover, ...]
    obstacle_share: float

    def describe(self) -> str:
        """Return one sentence for the scenario's description: the level and what it drew."""
        light, noise, friction = self.lighting, self.noise, self.friction
        d = np.asarray(light.direction)
        azimuth = math.degrees(math.atan2(d[1], d[0]))
        elevation = math.degrees(math.asin(d[2] / np.linalg.norm(d)))
        nominal = NoiseSpec()
        return (
            f"Drift {self.level:g}: light from azimuth {azimuth:.0f} deg, elevation {elevation:.0f} deg, "
            f"colour {list(light.color)}, ambient {light.ambient:g}, diffuse {light.diffuse:g}, specular "
            f"{light.specular:g}; depth noise x{noise.depth_subpixel / nominal.depth_subpixel:.2f} "
            f"(bias x{noise.depth_bias / nominal.depth_bias:.2f}), force noise "
            f"x{noise.force_std / nominal.force_std:.2f}; friction covers {friction.covers:g}, heads "
            f"{friction.heads:g}, obstacles {friction.obstacles:g}; obstacle share "
            f"{self.obstacle_share:.2f}."
        )


def draw_conditions(rng: np.random.Generator, level: float, covers: tuple[Cover, ...],
                    obstacle_share: float) -> DriftedConditions:
    """Draw a pack's drifted conditions; the draws are the same at every level, scaled by it."""
    lighting = _lighting(rng, level)
    noise = _noise(rng, level)
    friction = Friction(**{
        name: round(nominal + level * (float(rng.uniform(*drawn)) - nominal), 3)
        for name, (nominal, drawn) in FRICTION_RANGES.items()
    })
    coloured = tuple(c.model_copy(update={"color": _cover_color(rng, level, c.color)}) for c in covers)
    share = obstacle_share + level * max(0.0, FULL_OBSTACLE_SHARE - obstacle_share)
    return DriftedConditions(level, lighting, noise, friction, coloured, share)


def _lighting(rng: np.random.Generator, level: float) -> Lighting:
    """Turn, tint, dim or brighten the renderer's default light."""
    azimuth = NOMINAL_AZIMUTH + level * float(rng.uniform(-math.pi, math.pi))
    elevation = NOMINAL_ELEVATION + level * float(rng.uniform(*ELEVATION_TURN))
    direction = (math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                 math.sin(elevation))
    tint = 1.0 - level * rng.uniform(0.0, LIGHT_TINT, 3)
    n = NOMINAL_LIGHT
    return Lighting(
        direction=(round(direction[0], 4), round(direction[1], 4), round(direction[2], 4)),
        color=(round(float(tint[0]), 3), round(float(tint[1]), 3), round(float(tint[2]), 3)),
        ambient=round(n.ambient + level * float(rng.uniform(*AMBIENT_SHIFT)), 3),
        diffuse=round(n.diffuse * 2.0 ** (level * float(rng.uniform(-DIFFUSE_OCTAVES, DIFFUSE_OCTAVES))), 3),
        specular=round(n.specular + level * float(rng.uniform(0.0, SPECULAR_RISE)), 3),
    )


def _noise(rng: np.random.Generator, level: float) -> NoiseSpec:
    """Raise the depth camera's and, a little, the wrist sensor's noise."""
    n = NoiseSpec()
    depth = 1.0 + level * rng.uniform(*DEPTH_NOISE_RISE, 2)
    force = 1.0 + level * rng.uniform(0.0, FORCE_NOISE_RISE, 2)
    return n.model_copy(update={
        "depth_subpixel": round(n.depth_subpixel * float(depth[0]), 4),
        "depth_bias": round(n.depth_bias * float(depth[1]), 4),
        "force_std": round(n.force_std * float(force[0]), 3),
        "torque_std": round(n.torque_std * float(force[1]), 4),
    })


def _cover_color(rng: np.random.Generator, level: float,
                 nominal: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """Move a cover's colour towards a drawn one (never so dark that the camera sees black)."""
    channels = rng.uniform(COVER_SATURATION, 1.0, 3)
    drawn = float(rng.uniform(*COVER_BRIGHTNESS)) * channels / channels.max()
    r, g, b = (round(c + level * (float(t) - c), 3) for c, t in zip(nominal[:3], drawn, strict=True))
    return (r, g, b, nominal[3])
