"""Eye-in-hand RGB-D camera: tiny-renderer image, metric depth from the z-buffer, depth noise.

Noise model of a stereo depth camera: σ(z) = z²·subpixel/(f·B), a systematic error of about 1% of distance
(sign drawn from the seed), 1 mm quantisation, holes below the minimum range and at depth edges.
The frame's ``camera_pose`` is the OpenCV optical frame (x right, y down, z forward): a pixel
(u, v) with depth d lies at camera_pose · ((u − cx)·d/fx, (v − cy)·d/fy, d).

Trained models and golden traces depend on every pixel, so what saves time here changes none
(tests/sim/test_camera_frames.py compares with the plain implementation): links wholly out of view
are left out of the render, and the depth arithmetic runs in place with the same operations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as p

from domain import frames
from domain.frames import Transform
from domain.geometry import CameraFrame, CameraIntrinsics, Pose, Quat, Vec3
from sim.scenario import Lighting, NoiseSpec

#: Camera mount in the tool frame: beside the spindle (out of its own view), behind the tool point,
#: looking along −z.
MOUNT = (0.0, 0.075, 0.10)
FOV_DEG = 60.0
NEAR, FAR = 0.02, 1.5
EDGE_JUMP = 0.01  # m between neighbouring pixels counts as an edge
#: The optical frame in the tool frame: x = tool x, y = −tool y, z = −tool z.
OPTICAL = frames.quaternion(np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]]))
_RGB = np.arange(3)  # the colour channels of the renderer's RGBA pixels
#: eye, orientation, optical axes (x, y, z), view and projection matrix of one camera pose
_View = tuple[Vec3, Quat, tuple[Vec3, Vec3, Vec3], Any, Any]
#: Shapes the renderer draws as a tessellated hull (32 sides a ring): a tool's 13-shape socket costs
#: about 0.2 ms of vertex work a frame even when none of it is in view.
CURVED = (p.GEOM_SPHERE, p.GEOM_CAPSULE, p.GEOM_CYLINDER)
#: Slack (m) beyond a shape's bounding sphere before it counts as out of view: the renderer's hulls
#: stand up to their 1 mm convex margin proud of the true surface.
CULL_MARGIN = 0.003


class EyeInHandCamera:
    """Renders what the camera on the mounted tool sees."""

    def __init__(self, client: Any, rng: np.random.Generator, noise: NoiseSpec,
                 lighting: Lighting | None = None) -> None:
        self._p = client
        self._rng = rng
        self._noise = noise
        # without a light of its own the renderer is given none: its default light, pixel for pixel
        self._light: dict[str, Any] = lighting.render_arguments() if lighting is not None else {}
        self.bias = noise.depth_bias * (1.0 if rng.random() < 0.5 else -1.0)
        self._last_view: tuple[tuple[object, ...], _View] | None = None
        self._culling = OutOfViewCulling(client)
        self._work: dict[tuple[int, ...], _Workspace] = {}

    def pose(self, tool: Transform) -> Transform:
        """Optical-frame pose for a tool pose."""
        return frames.compose(tool, (MOUNT, OPTICAL))

    def intrinsics(self, width: int, height: int) -> CameraIntrinsics:
        """Pinhole intrinsics for a resolution (square pixels, vertical FOV fixed)."""
        f = height / 2 / math.tan(math.radians(FOV_DEG) / 2)
        return CameraIntrinsics(width, height, f, f, width / 2, height / 2)

    def capture(self, tool: Transform, width: int, height: int, time: float,
                segmentation: bool) -> CameraFrame:
        """Render one noisy frame from the tool pose."""
        eye, orn, axes, view, proj = self._view(tool, width, height)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        hidden = self._culling.hide(eye, axes, width / height)
        try:
            _, _, rgba, zbuf, seg = self._p.getCameraImage(width, height, view, proj,
                                                           renderer=p.ER_TINY_RENDERER, flags=flags, shadow=0,
                                                           **self._light)
        finally:
            self._culling.restore(hidden)
        # taking the colour channels is twice as fast as slicing off alpha and copying (same array)
        rgb = np.take(np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4), _RGB, axis=2)
        intrinsics = self.intrinsics(width, height)
        depth = self._noisy_depth(self._metric_depth(zbuf, width, height), intrinsics.fx)
        mask = np.asarray(seg, dtype=np.int32).reshape(height, width) if segmentation else None
        return CameraFrame(rgb=rgb, depth=depth, intrinsics=intrinsics, camera_pose=Pose(eye, orn), time=time,
                           segmentation=mask)

    def _view(self, tool: Transform, width: int, height: int) -> _View:
        """Optical pose, its axes, view and projection matrices for a tool pose, reused while it stays.

        Several frames are often taken from one pose; the rotation matrix (scipy) and the two matrix
        calls would cost a quarter of a millisecond each time for the same numbers.
        """
        key = (tuple(tool[0]), tuple(tool[1]), width, height)
        if self._last_view is None or self._last_view[0] != key:
            eye, orn = self.pose(tool)
            r = frames.rotation_matrix(orn)
            forward, down = r[:, 2], r[:, 1]
            view = self._p.computeViewMatrix(eye, (np.asarray(eye) + forward).tolist(), (-down).tolist())
            proj = self._p.computeProjectionMatrixFOV(FOV_DEG, width / height, NEAR, FAR)
            axes = tuple((float(x), float(y), float(z)) for x, y, z in r.T)
            self._last_view = (key, (eye, orn, (axes[0], axes[1], axes[2]), view, proj))
        return self._last_view[1]

    def _noisy_depth(self, z: np.ndarray, f: float) -> np.ndarray:
        n = self._noise
        work = self._work.get(z.shape)
        if work is None:
            work = self._work[z.shape] = _Workspace(z.shape)
        # In place in buffers kept per resolution (fresh ones page-fault every frame), but per pixel
        # the very IEEE operations of z·z·subpixel/(f·B), z·(1 + bias) + N·σ, round(·/1 mm)·1 mm and
        # the range and edge tests (products and sums swap exactly), from the same one normal draw:
        # the frame is bit for bit what the plain expressions give.
        noisy = self._rng.standard_normal(out=work.noise)
        sigma = np.multiply(z, z, out=work.scratch)
        sigma *= n.depth_subpixel
        sigma /= f * n.depth_baseline
        noisy *= sigma
        noisy += np.multiply(z, 1.0 + self.bias, out=work.scratch)
        noisy /= 0.001
        np.round(noisy, out=noisy)
        noisy *= 0.001
        holes = np.less(z, n.depth_min_range, out=work.holes)
        holes |= np.greater(z, FAR * 0.999, out=work.far)
        step = np.abs(np.subtract(z[:, 1:], z[:, :-1], out=work.dx), out=work.dx)  # to the left neighbour
        holes[:, 1:] |= np.greater(step, EDGE_JUMP, out=work.jump_x)
        step = np.abs(np.subtract(z[1:, :], z[:-1, :], out=work.dy), out=work.dy)  # to the one above
        holes[1:, :] |= np.greater(step, EDGE_JUMP, out=work.jump_y)
        depth = noisy.astype(np.float32)
        np.putmask(depth, holes, 0.0)
        return depth

    def _metric_depth(self, zbuf: Any, width: int, height: int) -> np.ndarray:
        """Metric depth (float64) from the z-buffer: FAR·NEAR / (FAR − (FAR − NEAR)·zb), in place."""
        work = self._work.get((height, width))
        if work is None:
            work = self._work[(height, width)] = _Workspace((height, width))
        z = work.depth
        np.copyto(z, np.asarray(zbuf).reshape(height, width))
        z *= FAR - NEAR
        np.subtract(FAR, z, out=z)
        np.divide(FAR * NEAR, z, out=z)
        return z


class _Workspace:
    """Buffers of one resolution for a frame's depth arithmetic."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        rows, cols = shape
        self.depth, self.noise, self.scratch = np.empty(shape), np.empty(shape), np.empty(shape)
        self.dx, self.dy = np.empty((rows, cols - 1)), np.empty((rows - 1, cols))
        self.holes, self.far = np.empty(shape, dtype=bool), np.empty(shape, dtype=bool)
        self.jump_x, self.jump_y = np.empty(self.dx.shape, dtype=bool), np.empty(self.dy.shape, dtype=bool)


@dataclass(frozen=True)
class _Cullable:
    """A link drawn only as curved shapes: (offset in the link frame, reach) per shape."""

    body: int
    link: int
    shapes: tuple[tuple[Vec3, float], ...]
    reach: float  # of all its shapes about the link frame's origin
    base_frame: Transform = ((0.0, 0.0, 0.0), frames.IDENTITY)  # the base's link frame in its inertial frame


class OutOfViewCulling:
    """Leaves links wholly outside the view frustum out of a render, without changing a pixel.

    The tiny renderer transforms every triangle of every shape each frame, in view or not, but skips
    a shape whose alpha is 0. Only links drawn entirely as curved shapes (the tools' sockets and
    fingers, cables, studs: hundreds of triangles each) are worth the bookkeeping. A link is hidden
    only when each of its shapes' bounding spheres lies beyond one of the frustum's four side planes,
    so no triangle of it can reach a pixel; its colour is put back right after the render.
    """

    def __init__(self, client: Any) -> None:
        self._p = client
        self._bodies: tuple[int, ...] | None = None
        self._links: tuple[_Cullable, ...] = ()

    def hide(self, eye: Vec3, axes: tuple[Vec3, Vec3, Vec3],
             aspect: float) -> list[tuple[int, int, Sequence[float]]]:
        """Make the out-of-view curved links transparent; return (body, link, colour) to restore.

        ``axes`` are the optical frame's x (right), y (down) and z (forward) in the world.
        """
        right, down, forward = axes
        tan_y = math.tan(math.radians(FOV_DEG) / 2)
        # (cos, sin) of the half-angles: the side plane's signed distance is |lateral|·cos − depth·sin
        planes = [(1 / math.hypot(1, t), t / math.hypot(1, t)) for t in (tan_y * aspect, tan_y)]

        def outside(centre: Sequence[float], reach: float) -> bool:
            d = [c - e for c, e in zip(centre, eye, strict=True)]
            depth = d[0] * forward[0] + d[1] * forward[1] + d[2] * forward[2]
            lateral = (d[0] * right[0] + d[1] * right[1] + d[2] * right[2],
                       d[0] * down[0] + d[1] * down[1] + d[2] * down[2])
            return any(abs(side) * c - depth * s > reach + CULL_MARGIN
                       for side, (c, s) in zip(lateral, planes, strict=True))

        hidden: list[tuple[int, int, Sequence[float]]] = []
        for item in self._cullables():
            if item.link < 0:  # the base pose is its centre of mass, visual frames hang off its link frame
                link = frames.compose(self._p.getBasePositionAndOrientation(item.body), item.base_frame)
            else:  # the pose the renderer was last given (not forward kinematics from the joint values)
                state = self._p.getLinkState(item.body, item.link)
                link = (state[4], state[5])
            if not outside(link[0], item.reach) and not all(
                    outside(frames.compose(link, (offset, frames.IDENTITY))[0], reach)
                    for offset, reach in item.shapes):
                continue
            colours = {tuple(v[7]) for v in self._p.getVisualShapeData(item.body) if v[1] == item.link}
            if len(colours) != 1:  # one colour puts every shape of the link back as it was
                continue
            colour = colours.pop()
            if colour[3] > 0.0:
                self._p.changeVisualShape(item.body, item.link, rgbaColor=(*colour[:3], 0.0))
                hidden.append((item.body, item.link, colour))
        return hidden

    def restore(self, hidden: list[tuple[int, int, Sequence[float]]]) -> None:
        """Give the hidden links their colours back."""
        for body, link, colour in hidden:
            self._p.changeVisualShape(body, link, rgbaColor=colour)

    def _cullables(self) -> tuple[_Cullable, ...]:
        """Return the links drawn only as curved shapes, found again when bodies come or go."""
        bodies = tuple(self._p.getBodyUniqueId(i) for i in range(self._p.getNumBodies()))
        if bodies != self._bodies:
            self._bodies = bodies
            links: list[_Cullable] = []
            for body in bodies:
                by_link: dict[int, list[Any]] = {}
                for v in self._p.getVisualShapeData(body):
                    by_link.setdefault(v[1], []).append(v)
                for link, visuals in sorted(by_link.items()):
                    if all(v[2] in CURVED for v in visuals):
                        shapes = tuple(((float(v[5][0]), float(v[5][1]), float(v[5][2])), _reach(v[2], v[3]))
                                       for v in visuals)
                        reach = max(math.hypot(*offset) + extent for offset, extent in shapes)
                        item = _Cullable(body, link, shapes, reach)
                        if link < 0:
                            inertial = self._p.getDynamicsInfo(body, link)[3:5]
                            item = _Cullable(body, link, shapes, reach, frames.invert(inertial))
                        links.append(item)
            self._links = tuple(links)
        return self._links


def _reach(kind: int, dims: Sequence[float]) -> float:
    """Radius about its centre of a sphere holding a curved shape (visual data's dimensions)."""
    if kind == p.GEOM_SPHERE:
        return float(dims[0])
    if kind == p.GEOM_CAPSULE:  # (length of the cylinder part, radius)
        return float(dims[0]) / 2 + float(dims[1])
    return math.hypot(float(dims[0]) / 2, float(dims[1]))  # cylinder: (length, radius)
