"""Labelled RGB-D frames for the fastener detector: random packs, randomised renders, true head boxes.

Each world is a top cover with a jittered grid of random screws and nuts (ISO M5–M12, small
tilts, raised by 0–2 mm of travel) and a vertical side cover with two more, laid out like the
locate bench's worlds but denser, so that a frame often holds several heads; plus a few cables
and foam blocks. For every frame one fastener is the target: clutter is dropped near (or over)
it and settles, and the eye-in-hand camera looks at it from the locate skill's viewing pose with
an aim error, camera tilt and stand-off jitter, and the depth-noise model scaled ×0.5–3. The
image then gets random lighting (gain, tint, gamma), a low-frequency texture and dirt and
scratches; covers, heads and obstacles random colours.

The labels are the simulator's truth: every head's top hexagon (its pose from the physics,
x through a flat) projected into the frame gives the box and the centre; the rendered
segmentation says which fraction of that hexagon the head itself shows (obstacles and the
frame's edge hide the rest). Everything is drawn from one seed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from domain import frames
from domain.geometry import CameraFrame, Pose
from domain.iso_hex import hex_size
from predicates.detector.detection_metrics import FloatBox, FrameTruth
from primitives.motion.approach import viewing_pose
from primitives.perception.camera_model import calibrated, focal, project
from sim.camera import MOUNT, OPTICAL, EyeInHandCamera
from sim.scenario import Cover, FastenerSpec, NoiseSpec, ObstacleSpec, Scenario
from sim.world import World, build_world

SIZES = ("M5", "M6", "M8", "M10", "M12", "M16", "M20")  # the scenario library's ISO range
PER_WORLD = 40  # frames rendered in one world before the next is built
FRAME = (320, 240)  # the locate skill's frame size
PIXEL_OFFSET = (0.0, -1.0)  # the locate skill's calibrated principal-point offset
SETTLE_STEPS = 60  # 1 ms physics steps for dropped clutter to come to rest
AWAY = (4.0, 4.0, 0.5)  # where unused obstacles wait, out of every view
VISIBLE = 0.6  # share of the head's top hexagon in view from which it must be found
GLIMPSE = 0.1  # share below which a head counts as not there at all
SIZE_TOLERANCE = 0.45  # the detectors' tolerance on the expected width across flats
SIZE_BAND = 0.1  # heads this close to the tolerance's edge may be reported or not
Progress = Callable[[str], None]


@dataclass(frozen=True)
class Randomisation:
    """The ranges one condition draws from."""

    depth_noise: tuple[float, float]  # scale of the depth model's sub-pixel noise
    aim_std: float  # m, error of the expected head position
    wander: float  # share of frames aimed up to 3 cm off the target (heads anywhere in the frame)
    tilt_deg: float  # camera pose jitter
    standoff: tuple[float, float]  # m
    clutter: int  # most obstacles dropped near the target
    lighting: bool  # random gain, tint and gamma
    colours: bool  # random colours of covers, heads and obstacles
    dirt: bool  # texture, dirt and scratches on the image


RANDOMISATION = {
    "nominal": Randomisation((1.0, 1.0), 0.001, 0.0, 0.3, (0.1185, 0.1215), 0, False, False, False),
    "randomised": Randomisation((3.0, 3.0), 0.003, 0.2, 1.5, (0.105, 0.135), 3, True, True, True),
    "training": Randomisation((0.5, 3.0), 0.003, 0.25, 1.5, (0.1, 0.14), 3, True, True, True),
}


@dataclass(frozen=True)
class HeadTruth:
    """One head as the camera sees it, from the simulator's truth."""

    box: FloatBox  # the projected top hexagon's box, continuous pixel coordinates
    centre_px: tuple[float, float]
    flats_px: float  # width across flats in the image
    kind: str
    size: str
    visible: float  # share of the top hexagon the head itself shows in the frame


@dataclass(frozen=True)
class DetectorFrame:
    """One labelled frame: what the camera saw, every head in it, the target's expected size."""

    frame: CameraFrame
    heads: tuple[HeadTruth, ...]
    expected_flats_px: float
    world: int

    def truth(
        self, flats_px: float | None = None, tolerance: float = SIZE_TOLERANCE - SIZE_BAND
    ) -> FrameTruth:
        """Return the heads to find (visible enough, of the size asked for) and those that may be found.

        A head must be found when it shows at least VISIBLE of its top, its centre is in the frame
        and its width across flats is within ``tolerance`` of ``flats_px`` (any width when None);
        every other head showing at least GLIMPSE may be found. The boxes are clipped to the frame.
        """
        must: list[FloatBox] = []
        may: list[FloatBox] = []
        for head in self.heads:
            if head.visible < GLIMPSE:
                continue
            sized = flats_px is None or abs(head.flats_px / flats_px - 1.0) < tolerance
            box = self._clipped(head.box)
            (must if head.visible >= VISIBLE and sized and self._inside(head) else may).append(box)
        return FrameTruth(tuple(must), tuple(may))

    def _clipped(self, box: FloatBox) -> FloatBox:
        """Return the part of ``box`` inside the frame (pixel edges at −0.5 and size − 0.5)."""
        w, h = self.frame.intrinsics.width - 0.5, self.frame.intrinsics.height - 0.5
        return (max(box[0], -0.5), max(box[1], -0.5), min(box[2], w), min(box[3], h))

    def _inside(self, head: HeadTruth) -> bool:
        u, v = head.centre_px
        return 0 <= u < self.frame.intrinsics.width and 0 <= v < self.frame.intrinsics.height


def _scenario(rng: np.random.Generator, index: int, colours: bool) -> Scenario:
    """Return a world: a jittered 4×3 grid of screws and nuts on the top cover, two on a side cover."""
    r, g, b = (float(c) for c in rng.uniform(0.1, 0.8, 3)) if colours else (0.25, 0.35, 0.55)
    colour = (r, g, b, 1.0)
    top = Cover(id="top", center=(0.0, 0.0, 0.1), size=(0.5, 0.34), color=colour)
    side = Cover(id="side", center=(0.3, 0.0, 0.05), normal="+x", size=(0.3, 0.08), color=colour)
    pitch = rng.uniform(0.055, 0.09, 2)
    fasteners = []
    for k in range(14):
        on_side = k >= 12
        if on_side:
            at = (-0.05 + 0.1 * (k - 12) + rng.uniform(-0.02, 0.02), rng.uniform(-0.01, 0.01))
        else:
            at = (
                pitch[0] * ((k % 4) - 1.5) + rng.uniform(-0.012, 0.012),
                pitch[1] * ((k // 4) - 1.0) + rng.uniform(-0.012, 0.012),
            )
        kind: Literal["screw", "nut"] = "nut" if rng.random() < 0.35 else "screw"
        tilt = tuple(float(np.clip(rng.normal(0.0, 1.0), -2.5, 2.5)) for _ in range(2))
        fasteners.append(
            FastenerSpec(
                id=f"d{k}",
                kind=kind,
                size=str(rng.choice(SIZES)),
                cover="side" if on_side else "top",
                at=at,
                tilt_deg=(tilt[0], tilt[1]),
                initial_travel_mm=float(rng.uniform(0.0, 2.0)),
            )
        )
    obstacles = []
    for k in range(2):
        length, radius = rng.uniform(0.06, 0.2), rng.uniform(0.002, 0.007)
        obstacles.append(ObstacleSpec(id=f"cable{k}", kind="cable", over="d0", size=(length, radius, 0.0)))
    for k in range(2):
        size = (rng.uniform(0.015, 0.05), rng.uniform(0.015, 0.05), rng.uniform(0.006, 0.025))
        obstacles.append(ObstacleSpec(id=f"foam{k}", kind="foam", over="d0", size=size))
    return Scenario(
        name=f"detector-{index}",
        seed=index,
        covers=(top, side),
        fasteners=tuple(fasteners),
        obstacles=tuple(obstacles),
    )


class DetectorScenes:
    """Renders labelled frames from a stream of randomised worlds."""

    def __init__(self, seed: int, condition: str = "training") -> None:
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.random = RANDOMISATION[condition]

    def frames(self, n: int, progress: Progress = lambda _: None) -> Iterator[DetectorFrame]:
        """Yield ``n`` labelled frames, world after world."""
        made, index = 0, 0
        while made < n:
            world_id = self.seed * 1000 + index
            world = build_world(_scenario(self.rng, world_id, self.random.colours), world_id)
            try:
                for _ in range(min(PER_WORLD, n - made)):
                    yield self._frame(world, world_id)
                    made += 1
            finally:
                world.client.disconnect()
            index += 1
            if index % 10 == 0:
                progress(f"  {made}/{n} frames")

    # -- the scene -------------------------------------------------------------------------------------
    def _frame(self, world: World, world_id: int) -> DetectorFrame:
        if self.random.colours:
            self._paint(world)
        target = str(self.rng.choice(list(world.fasteners)))
        self._clutter(world, target)
        frame, seg, expected = self._render(world, target)
        heads = tuple(h for f in world.fasteners.values() if (h := _head(frame, seg, f)) is not None)
        if self.random.lighting:
            frame = self._light(frame)
        if self.random.dirt:
            frame = self._dirt(frame)
        spec = world.fasteners[target].spec
        _, _, d0 = project(frame, expected)
        flats = focal(frame.intrinsics) * hex_size(spec.size).s / d0
        return DetectorFrame(frame, heads, flats, world_id)

    def _paint(self, world: World) -> None:
        client = world.client
        cover = self.rng.uniform(0.05, 0.85, 3)
        for body in world.covers.values():
            client.changeVisualShape(body, -1, rgbaColor=(*cover.tolist(), 1.0))
        for f in world.fasteners.values():
            if f.body >= 0:
                grey = float(self.rng.uniform(0.25, 0.95))
                tint = self.rng.uniform(0.8, 1.0, 3) * grey
                for link in range(-1, client.getNumJoints(f.body)):
                    client.changeVisualShape(f.body, link, rgbaColor=(*tint.tolist(), 1.0))
        for body in world.obstacles.values():
            client.changeVisualShape(body, -1, rgbaColor=(*self.rng.uniform(0.05, 1.0, 3).tolist(), 1.0))

    def _clutter(self, world: World, target: str) -> None:
        """Move every obstacle away, then drop up to ``clutter`` of them near or over the target."""
        client = world.client
        for body in world.obstacles.values():
            client.resetBasePositionAndOrientation(body, AWAY, frames.IDENTITY)
        fastener = world.fasteners[target]
        if self.random.clutter == 0 or fastener.spec.cover != "top":
            return
        count = int(self.rng.integers(0, self.random.clutter + 1))
        names = [str(x) for x in self.rng.permutation(list(world.obstacles))][:count]
        (hx, hy, hz), _ = fastener.head_pose()
        for k, name in enumerate(names):
            spec = next(o for o in world.scenario.obstacles if o.id == name)
            distance = (
                self.rng.uniform(0.0, 0.05) if self.rng.random() < 0.25 else self.rng.uniform(0.02, 0.06)
            )
            bearing, yaw = self.rng.uniform(0, 2 * math.pi, 2)
            lift = spec.size[1] if spec.kind == "cable" else 0.5 * spec.size[2]
            position = (
                hx + distance * math.cos(bearing),
                hy + distance * math.sin(bearing),
                hz + lift + 0.002 + 0.012 * k,
            )
            body = world.obstacles[name]
            client.resetBasePositionAndOrientation(
                body, position, frames.quat_axis_angle((0.0, 0.0, 1.0), float(yaw))
            )
            client.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for _ in range(SETTLE_STEPS if names else 0):
            client.stepSimulation()

    def _render(
        self, world: World, target: str
    ) -> tuple[CameraFrame, NDArray[np.int32], NDArray[np.float64]]:
        """Return the calibrated frame from a jittered viewing pose, its segmentation, the aim point."""
        fastener = world.fasteners[target]
        head = np.asarray(fastener.head_pose()[0], dtype=np.float64)
        u, v, normal = (
            np.asarray(a) for a in frames.cover_axes(world.scenario.cover(fastener.spec.cover).normal)
        )
        du, dv = self.rng.normal(0.0, self.random.aim_std, 2)
        if self.rng.random() < self.random.wander:
            du, dv = self.rng.uniform(-0.03, 0.03, 2)
        expected = head + du * u + dv * v
        standoff = float(self.rng.uniform(*self.random.standoff))
        tool = viewing_pose(expected, normal, standoff, Pose(MOUNT, OPTICAL))
        tilt = self.rng.normal(0.0, math.radians(self.random.tilt_deg), 2)
        jitter = frames.quat_mul(
            frames.quat_axis_angle((1.0, 0.0, 0.0), float(tilt[0])),
            frames.quat_axis_angle((0.0, 1.0, 0.0), float(tilt[1])),
        )
        scale = float(self.rng.uniform(*self.random.depth_noise))
        noise = NoiseSpec(depth_subpixel=0.08 * scale, depth_bias=float(self.rng.uniform(0.0, 0.015)))
        camera = EyeInHandCamera(world.client, self.rng, noise)
        raw = camera.capture((tool.position, frames.quat_mul(tool.orientation, jitter)), *FRAME, 0.0, True)
        assert raw.segmentation is not None
        frame = calibrated(dataclasses.replace(raw, segmentation=None), PIXEL_OFFSET)
        return frame, np.asarray(raw.segmentation, dtype=np.int32), head

    # -- the image -------------------------------------------------------------------------------------
    def _light(self, frame: CameraFrame) -> CameraFrame:
        """Return the frame under random lighting: gain, per-channel tint, offset, gamma, pixel noise."""
        gain = self.rng.uniform(0.5, 1.5) * self.rng.uniform(0.85, 1.15, 3)
        gamma = self.rng.uniform(0.7, 1.4)
        rgb = (frame.rgb.astype(np.float64) / 255.0) ** gamma * gain + self.rng.uniform(-0.08, 0.08)
        rgb += self.rng.normal(0.0, 0.02, rgb.shape)
        return dataclasses.replace(frame, rgb=np.clip(rgb * 255.0, 0, 255).astype(np.uint8))

    def _dirt(self, frame: CameraFrame) -> CameraFrame:
        """Return the frame with a low-frequency texture, dirt spots and scratches on the image."""
        h, w = frame.rgb.shape[:2]
        coarse = self.rng.normal(1.0, 0.12, (int(self.rng.integers(3, 12)), int(self.rng.integers(4, 16))))
        texture = cv2.resize(coarse.astype(np.float32), (w, h), interpolation=cv2.INTER_CUBIC)
        rgb = frame.rgb.astype(np.float32) * texture[..., None]
        overlay = rgb.copy()
        for _ in range(int(self.rng.integers(0, 12))):
            centre = (int(self.rng.integers(0, w)), int(self.rng.integers(0, h)))
            colour = self.rng.uniform(0, 90, 3) if self.rng.random() < 0.7 else self.rng.uniform(150, 255, 3)
            cv2.circle(overlay, centre, int(self.rng.integers(1, 7)), colour.tolist(), -1)
        for _ in range(int(self.rng.integers(0, 6))):
            a = (int(self.rng.integers(0, w)), int(self.rng.integers(0, h)))
            b = (a[0] + int(self.rng.integers(-60, 60)), a[1] + int(self.rng.integers(-60, 60)))
            cv2.line(overlay, a, b, self.rng.uniform(120, 255, 3).tolist(), 1)
        alpha = float(self.rng.uniform(0.3, 0.8))
        rgb = alpha * overlay + (1.0 - alpha) * rgb
        return dataclasses.replace(frame, rgb=np.clip(rgb, 0, 255).astype(np.uint8))


def _head(frame: CameraFrame, seg: NDArray[np.int32], fastener: object) -> HeadTruth | None:
    """Return the true head of ``fastener`` in the frame, or None when it is behind the camera."""
    from sim.thread_model import ThreadedFastener

    assert isinstance(fastener, ThreadedFastener)
    if fastener.body < 0:
        return None
    position, orientation = fastener.head_pose()
    rot = frames.rotation_matrix(orientation)
    size = hex_size(fastener.spec.size)
    radius = size.s / math.sqrt(3.0)  # centre to corner; x runs through a flat, corners at ±30°
    angles = np.radians(30.0 + 60.0 * np.arange(6))
    corners = np.asarray(position) + radius * (
        np.cos(angles)[:, None] * rot[:, 0] + np.sin(angles)[:, None] * rot[:, 1]
    )
    projected = np.array([project(frame, c) for c in corners])
    u, v, depth = project(frame, np.asarray(position, dtype=np.float64))
    if depth <= 0.0 or (projected[:, 2] <= 0.0).any():
        return None
    polygon = projected[:, :2]
    box = (
        float(polygon[:, 0].min()),
        float(polygon[:, 1].min()),
        float(polygon[:, 0].max()),
        float(polygon[:, 1].max()),
    )
    area = float(cv2.contourArea(polygon.astype(np.float32)))
    h, w = seg.shape
    if box[2] < 0 or box[3] < 0 or box[0] >= w or box[1] >= h or area <= 0.0:
        return HeadTruth(
            box, (u, v), focal(frame.intrinsics) * size.s / depth, fastener.spec.kind, fastener.spec.size, 0.0
        )
    mask = np.zeros((h, w), dtype=np.uint8)
    # the calibrated projection is where the renderer draws a point, segmentation included
    cv2.fillConvexPoly(mask, np.round(polygon * 16).astype(np.int32), 1, shift=4)
    shown = int(((seg & ((1 << 24) - 1)) == fastener.body)[mask > 0].sum())
    visible = min(1.0, shown / area)
    return HeadTruth(
        box, (u, v), focal(frame.intrinsics) * size.s / depth, fastener.spec.kind, fastener.spec.size, visible
    )
