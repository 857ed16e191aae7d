"""Labelled clearance evidence from the simulator: cables and foam over or near heads, randomised.

Each world is a cover with random screws and nuts of every ISO size the scenario schema knows
(M4–M24; mostly M5–M12, the sizes of a generated pack), packed as densely as a generated
pack packs them (``sim/pack_generator.py``: 2.5 head diameters between centres, so a neighbour's
head shows in the crop), and a handful of cables and foam blocks of random sizes. For every
sample one fastener is the target; obstacles are dropped over it, near it or elsewhere and settle
under gravity, then the eye-in-hand camera looks at it from a jittered viewing pose at the
distance locate views it from (nearer for a small nut), with the depth-noise model scaled
×0.5–3, and the head measurer of the locate skill turns the frame into
:class:`~domain.evidence.ClearanceEvidence`. The label is
the simulator's truth: rays cast down the tool footprint (the stud of a nut left out) say which
fraction of it an obstacle covers above the head top; at 12 % or more the head is obstructed.
Covers, heads and obstacles get random colours, and the image random lighting (gain, tint, gamma).
Everything is drawn from one seed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np

from domain import frames
from domain.evidence import ClearanceEvidence
from domain.geometry import CameraFrame, Pose
from domain.iso_hex import hex_size
from domain.observation import FastenerKind, FastenerReading
from primitives.cell_config import LocateConfig
from primitives.motion.approach import viewing_pose
from primitives.perception.camera_model import calibrated, focal
from primitives.perception.detector import ClassicalDetector
from primitives.perception.head_measurement import OBSTACLE_MARGIN, HeadMeasurer
from primitives.skills.locate import viewing_distance
from sim.camera import MOUNT, OPTICAL, EyeInHandCamera
from sim.scenario import Cover, FastenerSpec, NoiseSpec, ObstacleSpec, Scenario
from sim.world import World, build_world

SIZES = ("M4", "M5", "M6", "M8", "M10", "M12", "M14", "M16", "M20", "M24")
SIZE_WEIGHTS = (1.0, 2.0, 2.0, 2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 1.0)  # a generated pack's M5–M12 twice as often
PER_WORLD = 60  # samples drawn in one world before the next is built
FASTENERS = 8
PITCH = (2.5, 4.0)  # head diameters (across corners) between neighbouring centres: a generated pack's
CLUSTER = (0.3, 0.2)  # m, the part of the cover the heads are placed in
FOOTPRINT = 0.015  # m, the tool footprint radius of the head measurer
COVERED = 0.12  # true covered fraction of the footprint at which the head counts as obstructed
SETTLE_STEPS = 100  # 1 ms physics steps for a dropped obstacle to come to rest
AWAY = (4.0, 4.0, 0.5)  # where unused obstacles wait, out of every view
CONDITIONS = ("nominal", "randomised", "training")
LOCATE = LocateConfig()  # where locate's camera stands
Progress = Callable[[str], None]


@dataclass(frozen=True)
class Randomisation:
    """The ranges one condition draws from."""

    depth_noise: tuple[float, float]  # scale of the depth model's sub-pixel noise
    aim_std: float  # m, error of the expected head position (drawing or Kalman estimate)
    tilt_deg: float  # camera pose jitter
    standoff: tuple[float, float]  # m
    clutter: int  # extra obstacles dropped near the target
    lighting: bool  # random gain, tint and gamma of the image
    colours: bool  # random colours of covers, heads and obstacles


RANDOMISATION = {
    "nominal": Randomisation((1.0, 1.0), 0.0008, 0.3, (0.1185, 0.1215), 0, False, False),
    "randomised": Randomisation((3.0, 3.0), 0.002, 1.5, (0.105, 0.135), 3, True, True),
    "training": Randomisation((0.5, 3.0), 0.002, 1.5, (0.105, 0.135), 2, True, True),
}


@dataclass(frozen=True)
class ClearanceSample:
    """One labelled view: the evidence, whether something truly lies over the head, how much."""

    evidence: ClearanceEvidence
    obstructed: bool
    covered: float  # true fraction of the footprint covered above the head top


def _scenario(rng: np.random.Generator, index: int) -> Scenario:
    """Return a world of FASTENERS random screws and nuts packed on one cover, with cables and foam."""
    r, g, b = (float(c) for c in rng.uniform(0.1, 0.8, 3))
    top = Cover(id="top", center=(0.0, 0.0, 0.1), size=(0.5, 0.34), color=(r, g, b, 1.0))
    fasteners: list[FastenerSpec] = []
    for k in range(FASTENERS):
        kind: Literal["screw", "nut"] = "nut" if rng.random() < 0.3 else "screw"
        metric = str(rng.choice(SIZES, p=np.asarray(SIZE_WEIGHTS) / sum(SIZE_WEIGHTS)))
        at = _packed_place(rng, hex_size(metric).e, fasteners)
        if at is not None:
            fasteners.append(FastenerSpec(id=f"c{k}", kind=kind, size=metric, cover="top", at=at))
    obstacles = []
    for k in range(4):
        length, radius = rng.uniform(0.06, 0.2), rng.uniform(0.002, 0.007)
        obstacles.append(ObstacleSpec(id=f"cable{k}", kind="cable", over="c0", size=(length, radius, 0.0)))
    for k in range(3):
        size = (rng.uniform(0.015, 0.05), rng.uniform(0.015, 0.05), rng.uniform(0.006, 0.025))
        obstacles.append(ObstacleSpec(id=f"foam{k}", kind="foam", over="c0", size=size))
    return Scenario(
        name=f"clearance-{index}",
        seed=index,
        covers=(top,),
        fasteners=tuple(fasteners),
        obstacles=tuple(obstacles),
    )


def _packed_place(
    rng: np.random.Generator, e: float, placed: list[FastenerSpec], tries: int = 200
) -> tuple[float, float] | None:
    """Return a place in the cluster PITCH[0]–PITCH[1] head diameters from a placed head, or None.

    The first head goes anywhere in the cluster; each later one beside a random earlier one, at
    least PITCH[0] diameters (the larger head's) from every head, as a generated pack spaces them.
    """
    half = (0.5 * CLUSTER[0], 0.5 * CLUSTER[1])
    for _ in range(tries):
        if placed:
            anchor = placed[int(rng.integers(len(placed)))]
            gap = float(rng.uniform(*PITCH)) * max(e, hex_size(anchor.size).e)
            bearing = float(rng.uniform(0.0, 2 * math.pi))
            at = (anchor.at[0] + gap * math.cos(bearing), anchor.at[1] + gap * math.sin(bearing))
        else:
            at = (float(rng.uniform(-half[0], half[0])), float(rng.uniform(-half[1], half[1])))
        inside = abs(at[0]) <= half[0] and abs(at[1]) <= half[1]
        apart = all(
            math.hypot(at[0] - o.at[0], at[1] - o.at[1]) >= PITCH[0] * max(e, hex_size(o.size).e)
            for o in placed
        )
        if inside and apart:
            return (round(at[0], 4), round(at[1], 4))
    return None


class ClearanceScenes:
    """Draws labelled samples from a stream of randomised worlds."""

    def __init__(self, seed: int, condition: str = "training") -> None:
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.random = RANDOMISATION[condition]
        self.detector = ClassicalDetector()

    def samples(self, n: int, progress: Progress = lambda _: None) -> list[ClearanceSample]:
        """Return ``n`` labelled samples."""
        out: list[ClearanceSample] = []
        index = 0
        while len(out) < n:
            world = build_world(_scenario(self.rng, self.seed * 1000 + index), self.seed * 1000 + index)
            try:
                for sample in self._world_samples(world, min(PER_WORLD, n - len(out))):
                    out.append(sample)
            finally:
                world.client.disconnect()
            index += 1
            if index % 10 == 0:
                progress(f"  {len(out)}/{n} samples")
        return out

    def _world_samples(self, world: World, count: int) -> Iterator[ClearanceSample]:
        if self.random.colours:
            self._paint(world)
        for _ in range(count):
            target = str(self.rng.choice(list(world.fasteners)))
            self._arrange(world, target)
            yield self._view(world, target)

    # -- the scene -------------------------------------------------------------------------------------
    def _paint(self, world: World) -> None:
        client = world.client
        for f in world.fasteners.values():
            if f.body >= 0:
                grey = float(self.rng.uniform(0.3, 0.95))
                tint = self.rng.uniform(0.85, 1.0, 3) * grey
                for link in range(-1, client.getNumJoints(f.body)):
                    client.changeVisualShape(f.body, link, rgbaColor=(*tint.tolist(), 1.0))
        for body in world.obstacles.values():
            client.changeVisualShape(body, -1, rgbaColor=(*self.rng.uniform(0.05, 1.0, 3).tolist(), 1.0))

    def _arrange(self, world: World, target: str) -> None:
        """Move every obstacle away, then drop some over, near and around the target and settle them."""
        client = world.client
        names = list(world.obstacles)
        for body in world.obstacles.values():
            client.resetBasePositionAndOrientation(body, AWAY, frames.IDENTITY)
        order = [str(x) for x in self.rng.permutation(names)]
        mode = self.rng.choice(("over", "near", "edge", "none"), p=(0.4, 0.25, 0.15, 0.2))
        dropped = order[: 0 if mode == "none" else 1]
        extra = int(self.rng.integers(0, self.random.clutter + 1))
        for k, name in enumerate(order[len(dropped) : len(dropped) + extra]):
            self._drop(world, name, target, "near", height=0.002 + 0.012 * k)
        for name in dropped:
            self._drop(world, name, target, str(mode), height=0.0)
        for _ in range(SETTLE_STEPS):
            client.stepSimulation()

    def _drop(self, world: World, name: str, target: str, mode: str, height: float) -> None:
        """Place obstacle ``name`` just above its resting height, ``mode`` away from the target's axis."""
        (hx, hy, hz), _ = world.fasteners[target].head_pose()
        spec = next(o for o in world.scenario.obstacles if o.id == name)
        reach = spec.size[1] if spec.kind == "cable" else 0.5 * max(spec.size[0], spec.size[1])
        distance = {
            "over": self.rng.uniform(0.0, 0.008),
            "edge": self.rng.uniform(0.008, FOOTPRINT + reach),
            "near": FOOTPRINT + reach + self.rng.uniform(0.0, 0.03),
        }[mode]
        bearing, yaw = self.rng.uniform(0, 2 * math.pi, 2)
        if spec.kind == "cable":  # the cable's axis passes ``distance`` from the head's centre
            yaw = bearing + math.pi / 2
        lift = spec.size[1] if spec.kind == "cable" else 0.5 * spec.size[2]
        position = (
            hx + distance * math.cos(bearing),
            hy + distance * math.sin(bearing),
            hz + lift + 0.001 + height,
        )
        orientation = frames.quat_axis_angle((0.0, 0.0, 1.0), float(yaw))
        body = world.obstacles[name]
        world.client.resetBasePositionAndOrientation(body, position, orientation)
        world.client.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    # -- the view and its label --------------------------------------------------------------------------
    def _view(self, world: World, target: str) -> ClearanceSample:
        fastener = world.fasteners[target]
        head = np.asarray(fastener.head_pose()[0], dtype=np.float64)
        normal = np.array([0.0, 0.0, 1.0])
        expected = head + np.append(self.rng.normal(0.0, self.random.aim_std, 2), 0.0)
        scale = float(self.rng.uniform(*self.random.depth_noise))
        noise = NoiseSpec(depth_subpixel=0.08 * scale, depth_bias=float(self.rng.uniform(0.0, 0.015)))
        camera = EyeInHandCamera(world.client, self.rng, noise)
        standoff = self._standoff(fastener.spec, focal(camera.intrinsics(320, 240)))
        tool = viewing_pose(expected, normal, standoff, Pose(MOUNT, OPTICAL))
        tilt = self.rng.normal(0.0, math.radians(self.random.tilt_deg), 2)
        jitter = frames.quat_mul(
            frames.quat_axis_angle((1.0, 0.0, 0.0), float(tilt[0])),
            frames.quat_axis_angle((0.0, 1.0, 0.0), float(tilt[1])),
        )
        frame = camera.capture(
            (tool.position, frames.quat_mul(tool.orientation, jitter)), 320, 240, 0.0, False
        )
        if self.random.lighting:
            frame = self._light(frame)
        spec = fastener.spec
        measurer = HeadMeasurer(self.detector, hex_size(spec.size), spec.kind)
        view = measurer.measure(calibrated(frame, (0.0, -1.0)), expected, self.rng)
        assert view.clearance is not None
        covered = covered_fraction(world, target)
        return ClearanceSample(view.clearance, covered >= COVERED, covered)

    def _standoff(self, spec: FastenerSpec, focal_px: float) -> float:
        """Return the camera's distance: the condition's range, shifted as locate nears a small nut."""
        drawn = float(self.rng.uniform(*self.random.standoff))
        reading = FastenerReading(spec.id, FastenerKind(spec.kind), spec.size)
        nearer = LOCATE.standoff - viewing_distance(LOCATE, reading, focal_px)
        return max(LOCATE.min_standoff, drawn - nearer)

    def _light(self, frame: CameraFrame) -> CameraFrame:
        """Return the frame under random lighting: gain, per-channel tint, offset and gamma."""
        gain = self.rng.uniform(0.5, 1.5) * self.rng.uniform(0.85, 1.15, 3)
        gamma = self.rng.uniform(0.7, 1.4)
        rgb = (frame.rgb.astype(np.float64) / 255.0) ** gamma * gain + self.rng.uniform(-0.08, 0.08)
        rgb += self.rng.normal(0.0, 0.02, rgb.shape)
        return dataclasses.replace(frame, rgb=np.clip(rgb * 255.0, 0, 255).astype(np.uint8))


def covered_fraction(world: World, target: str, rings: int = 8, per_ring: int = 24) -> float:
    """Return the fraction of the target's tool footprint with an obstacle above its head top (truth)."""
    fastener = world.fasteners[target]
    (hx, hy, hz), _ = fastener.head_pose()
    stud = 0.36 * hex_size(fastener.spec.size).s if fastener.spec.kind == "nut" else 0.0
    starts, ends, weights = [], [], []
    for i in range(rings):
        # rings of equal area between the stud and the footprint's edge
        r = math.sqrt(stud**2 + (FOOTPRINT**2 - stud**2) * (i + 0.5) / rings)
        for j in range(per_ring):
            a = 2 * math.pi * (j + 0.5 * (i % 2)) / per_ring
            x, y = hx + r * math.cos(a), hy + r * math.sin(a)
            starts.append((x, y, hz + 0.2))
            ends.append((x, y, hz + OBSTACLE_MARGIN))
            weights.append(1.0)
    obstacles = set(world.obstacles.values())
    hits = world.client.rayTestBatch(starts, ends)
    covered = sum(w for hit, w in zip(hits, weights, strict=True) if hit[0] in obstacles)
    return covered / sum(weights)
