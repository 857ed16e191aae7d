"""The eye-in-hand camera's frames are bit for bit those of the plain implementation it replaced.

Trained models and golden traces depend on the pixels, so the faster capture (in-place depth noise,
links out of view left out of the render, the view matrices reused) must not change one: rgb,
noisy depth and segmentation are compared exactly with :class:`PlainCamera`, a verbatim copy of the
capture before it was sped up, rendering the same world with a generator in the same state — over
library and generated scenarios (level, tilted and vertical covers) and poses like the skills' (along
a fastener's axis at 0.08–0.2 m, oblique, wide views of the pack and the tray's sides).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pybullet as p
import pytest

from domain import frames
from domain.frames import Transform
from domain.geometry import CameraFrame, Pose
from sim.backend import PyBulletBackend
from sim.camera import EDGE_JUMP, FAR, FOV_DEG, NEAR, EyeInHandCamera
from sim.pack_generator import generate_pack
from sim.scenario import NoiseSpec, Scenario, load_scenario
from sim.world import build_backend, park_pose

SCENARIOS = {
    **{name: load_scenario(name) for name in ("pack16", "tilted_cover", "m10_vertical", "sizes_row")},
    "gen-0-0002": generate_pack(0, 2),  # top cover and walls facing +x and −y
    "gen-0-0005": generate_pack(0, 5),
}


class PlainCamera(EyeInHandCamera):
    """The capture as it was before the speed-up (everything rendered, plain numpy), for reference."""

    def capture(self, tool: Transform, width: int, height: int, time: float,
                segmentation: bool) -> CameraFrame:
        eye, orn = self.pose(tool)
        r = frames.rotation_matrix(orn)
        forward, down = r[:, 2], r[:, 1]
        view = self._p.computeViewMatrix(eye, (np.asarray(eye) + forward).tolist(), (-down).tolist())
        proj = self._p.computeProjectionMatrixFOV(FOV_DEG, width / height, NEAR, FAR)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, zbuf, seg = self._p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                                                       flags=flags, shadow=0)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
        zb = np.asarray(zbuf, dtype=np.float64).reshape(height, width)
        depth = self._noisy_depth(FAR * NEAR / (FAR - (FAR - NEAR) * zb), self.intrinsics(width, height).fx)
        mask = np.asarray(seg, dtype=np.int32).reshape(height, width) if segmentation else None
        return CameraFrame(rgb=rgb, depth=depth, intrinsics=self.intrinsics(width, height),
                           camera_pose=Pose(eye, orn), time=time, segmentation=mask)

    def _noisy_depth(self, z: np.ndarray, f: float) -> np.ndarray:
        n = self._noise
        sigma = z * z * n.depth_subpixel / (f * n.depth_baseline)
        noisy = z * (1.0 + self.bias) + self._rng.standard_normal(z.shape) * sigma
        noisy = np.round(noisy / 0.001) * 0.001
        edges = np.zeros(z.shape, dtype=bool)
        edges[:, 1:] |= np.abs(np.diff(z, axis=1)) > EDGE_JUMP
        edges[1:, :] |= np.abs(np.diff(z, axis=0)) > EDGE_JUMP
        holes = (z < n.depth_min_range) | (z > FAR * 0.999) | edges
        noisy[holes] = 0.0
        return noisy.astype(np.float32)


def looking_at(position: tuple[float, float, float], target: tuple[float, float, float]) -> Transform:
    """A tool pose at ``position`` whose camera (looking along −tool z) faces ``target``."""
    z = np.subtract(position, target)
    z /= np.linalg.norm(z)
    x = np.cross((0.0, 0.0, 1.0), z) if abs(z[2]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    rotation = np.column_stack((x, np.cross(z, x), z))
    return ((position[0], position[1], position[2]), frames.quaternion(rotation))


def skill_poses(backend: PyBulletBackend) -> Iterator[Transform]:
    """Tool poses like the skills': along fasteners' axes, tilted about them, and wide views."""
    scenario = backend.world.scenario
    per_cover: dict[str, int] = {}
    for prior in backend.priors():
        cover = scenario.fastener(prior.fastener_id).cover
        per_cover[cover] = per_cover.get(cover, 0) + 1
        if per_cover[cover] > 2:
            continue
        head, orn = prior.nominal_pose.position, prior.nominal_pose.orientation
        for distance in (0.08, 0.15, 0.2):
            yield frames.compose((head, orn), ((0.0, 0.0, distance), frames.IDENTITY))
        for axis, degrees in (((1.0, 0.0, 0.0), 25.0), ((0.0, 1.0, 0.0), -30.0)):
            tilted = frames.quat_mul(orn, frames.quat_axis_angle(axis, math.radians(degrees)))
            yield frames.compose((head, tilted), ((0.0, 0.0, 0.14), frames.IDENTITY))
    centre = (scenario.tray.center[0], scenario.tray.center[1], scenario.tray.height)
    yield looking_at((centre[0], centre[1], 0.7), centre)
    yield looking_at((centre[0] + 0.45, centre[1] - 0.5, 0.35), centre)  # the tray's sides, the walls
    yield looking_at((centre[0] - 0.55, centre[1] + 0.3, 0.2), centre)


def twin_cameras(backend: PyBulletBackend, seed: int) -> tuple[EyeInHandCamera, PlainCamera]:
    noise = backend.world.scenario.noise
    return (EyeInHandCamera(backend._p, np.random.default_rng(seed), noise),
            PlainCamera(backend._p, np.random.default_rng(seed), noise))


def visual_state(client: Any) -> list[tuple[Any, ...]]:
    """Every body's visual shape data (colours included)."""
    return [tuple(client.getVisualShapeData(client.getBodyUniqueId(i))) for i in range(client.getNumBodies())]


def segmentation(frame: CameraFrame) -> tuple[np.ndarray, np.ndarray]:
    """The frame's rgb and body-id mask (a frame asked with ``segmentation``)."""
    assert frame.segmentation is not None
    return frame.rgb, frame.segmentation


def assert_same(new: CameraFrame, old: CameraFrame, where: str) -> None:
    rgb = int(np.any(new.rgb != old.rgb, axis=2).sum())
    depth = int((new.depth.view(np.uint32) != old.depth.view(np.uint32)).sum())
    assert (rgb, depth) == (0, 0), f"{where}: {rgb} rgb and {depth} depth pixels differ"
    assert new.rgb.dtype == old.rgb.dtype and new.rgb.flags.c_contiguous
    assert new.depth.dtype == old.depth.dtype and new.depth.shape == old.depth.shape
    if old.segmentation is None:
        assert new.segmentation is None
    else:
        assert new.segmentation is not None
        assert np.array_equal(new.segmentation, old.segmentation), where
    assert new.camera_pose == old.camera_pose and new.intrinsics == old.intrinsics


def test_depth_noise_matches_the_plain_expressions_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    z = rng.uniform(0.03, 1.6, (120, 160))
    z[::5] = np.round(z[::5] / 0.001) * 0.001 + 0.0005  # (nearly) on the 1 mm rounding's ties
    z[1::5] = np.nextafter(z[::5], 0.0)
    z[40:60, 40:60] = 0.05  # nearer than the minimum range
    z[80:, 100:] += 0.02  # a step edge
    for noise in (NoiseSpec(), NoiseSpec(depth_subpixel=0.0, depth_bias=0.0)):  # noiseless: ties bare
        new = EyeInHandCamera(None, np.random.default_rng(5), noise)
        plain = PlainCamera(None, np.random.default_rng(5), noise)
        for f in (103.9, 207.8, 415.7):
            depth, expected = new._noisy_depth(z, f), plain._noisy_depth(z, f)
            assert depth.dtype == expected.dtype
            assert np.array_equal(depth.view(np.uint32), expected.view(np.uint32))
            assert new._rng.bit_generator.state == plain._rng.bit_generator.state


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_frames_equal_the_plain_capture(name: str) -> None:
    scenario: Scenario = SCENARIOS[name]
    backend = build_backend(scenario)
    new_camera, old_camera = twin_cameras(backend, scenario.seed)
    carrier = backend._body().carrier
    before = visual_state(backend._p)
    try:
        for k, pose in enumerate(skill_poses(backend)):
            carrier.teleport(pose)  # the mounted tool where the camera is, as in a real frame
            tool = carrier.pose()
            width, height = ((160, 120), (320, 240), (320, 240), (640, 480))[k % 4] if k < 8 else (320, 240)
            masked = k % 3 == 1
            for _ in range(2):  # a repeated pose reuses its view matrices
                new = new_camera.capture(tool, width, height, 0.0, masked)
                old = old_camera.capture(tool, width, height, 0.0, masked)
                assert_same(new, old, f"{name} pose {k} at {width}×{height}")
                assert new_camera._rng.bit_generator.state == old_camera._rng.bit_generator.state
        assert visual_state(backend._p) == before  # every colour the culling hid is back
    finally:
        backend.close()


def test_out_of_view_links_are_left_out_and_get_their_colours_back() -> None:
    backend = build_backend(SCENARIOS["pack16"])
    try:
        camera, plain = twin_cameras(backend, 7)
        first = backend.priors()[0].nominal_pose  # the bench's view: 0.15 m over the first fastener
        carrier = backend._body().carrier
        carrier.teleport(frames.compose((first.position, first.orientation),
                                        ((0.0, 0.0, 0.15), frames.IDENTITY)))
        mounted = backend._body().body
        parked = [(i, t.body) for i, t in enumerate(backend.world.tool_bodies()) if t.body != mounted]
        studs = [f.body for f in backend.world.fasteners.values() if f.spec.kind == "nut"]
        views = [looking_at((x + 0.05, y + 0.05, z + 0.12), (x, y, z))
                 for (x, y, z), _ in (park_pose(i) for i, _ in parked)]
        views.append(looking_at((0.0, 0.0, 0.7), (0.0, 0.0, 0.1)))  # the whole pack: cable and studs
        before = [segmentation(plain.capture(view, 320, 240, 0.0, True)) for view in views]
        for (_, mask), (_, body) in zip(before, parked, strict=False):
            assert (mask == body).any()
        assert all((before[-1][1] == stud).any() for stud in studs)

        eye, _, axes, _, _ = camera._view(carrier.pose(), 320, 240)
        hidden = camera._culling.hide(eye, axes, 320 / 240)
        camera._culling.restore(hidden)
        bodies = {body for body, _, _ in hidden}
        assert {body for _, body in parked} | {mounted} | set(studs) <= bodies  # 3 m away, beside the lens
        assert backend.world.obstacles["cable1"] not in bodies  # in view
        camera.capture(carrier.pose(), 320, 240, 0.0, False)
        eye, _, axes, _, _ = camera._view(views[0], 320, 240)  # at a parked tool: the pack is out of view
        hidden = camera._culling.hide(eye, axes, 320 / 240)
        camera._culling.restore(hidden)
        assert backend.world.obstacles["cable1"] in {body for body, _, _ in hidden}
        camera.capture(views[0], 320, 240, 0.0, True)

        for view, (rgb, mask) in zip(views, before, strict=True):
            again, again_mask = segmentation(plain.capture(view, 320, 240, 0.0, True))
            assert np.array_equal(again, rgb) and np.array_equal(again_mask, mask)
    finally:
        backend.close()
