"""locate: the screw's pose from the eye-in-hand RGB-D camera with Kalman loop positioning.

Neurosymbolic paper §III.B: detect the head, fit the cover plane by RANSAC for
the normal, and fuse views in a Kalman filter (eq. 1–4), re-centring the camera
above the filtered estimate after each view, until the position variance is
below a threshold. The hex yaw comes from the vision paper's side fits. The
view also says whether something lies over the fastener (target-clear).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from domain.evidence import ClearanceEvidence
from domain.frames import frame_from_normal, pose_at, rotation_matrix
from domain.geometry import Pose
from domain.iso_hex import hex_size
from domain.observation import FastenerKind, FastenerReading, Fault
from domain.outcome import Outcome, OutcomeStatus
from primitives.cell_config import LocateConfig
from primitives.motion.approach import measured_camera_mount, viewing_pose
from primitives.motion.transit import transit
from primitives.perception.camera_model import calibrated, focal
from primitives.perception.detection_telemetry import record_detection
from primitives.perception.head_measurement import HeadMeasurer, HeadView
from primitives.perception.hex_pose import periodic_mean
from primitives.perception.kalman_pose import PoseKalman, measurement_noise
from primitives.primitive import Context, Primitive

FloatArray = NDArray[np.float64]
DRAWING_HEIGHT_STD = 0.0003  # m, the cover plane's height in the pack drawing
DEPTH_SCALE_ERROR = 0.01  # of distance: the depth camera's systematic error, the same in every view
OBSTRUCTED = 0.12  # fraction of the tool footprint above the head that means "something lies over it"
# fraction of the footprint above the head top past which something is named as maybe lying there:
# below OBSTRUCTED the rule calls the head clear, but the crop's grounding may not, and an obstacle
# must have a name for obstructs to be grounded of it and for a push to be planned against it
SUSPECTED = 0.005
# loose cables and foam rest only on covers facing up (the scenario schema puts obstacles on horizontal
# covers only): over a fastener on a wall nothing can be pushed off, so no push is planned there
RESTING = 0.7  # cos of the largest cover tilt from level an obstacle can lie on (45°)
SEEN_STD_MM = 1.0  # mm: a pose an earlier look put this surely is kept by a look that sees no head


@dataclass
class LocateResult:
    """What the camera loop produced for one fastener."""

    kalman: PoseKalman
    views: list[HeadView]
    yaw: float | None

    @property
    def seen(self) -> list[HeadView]:
        """Return the views in which the head was found."""
        return [v for v in self.views if v.found]

    def obstruction(self) -> float:
        """Return the largest obstructed fraction over the views."""
        return max((v.obstruction for v in self.views), default=0.0)

    def clearance(self) -> ClearanceEvidence | None:
        """Return the crop of the most obstructed view, the evidence target-clear is grounded from."""
        worst = max(self.views, key=lambda v: v.obstruction, default=None)
        return None if worst is None else worst.clearance


def viewing_distance(cfg: LocateConfig, reading: FastenerReading, focal_px: float | None) -> float:
    """Return the camera's distance from the head: the configured one, nearer for a small nut.

    A nut is seen with at least :attr:`LocateConfig.nut_flats_px` pixels across its flats once
    the camera's focal length is known (from the first frame the skills took).
    """
    if reading.kind is not FastenerKind.NUT or focal_px is None:
        return cfg.standoff
    near = focal_px * hex_size(reading.size).s / cfg.nut_flats_px
    return float(min(cfg.standoff, max(cfg.min_standoff, near)))


class Locate(Primitive):
    """Kalman loop positioning of a fastener from camera views (no tool requirement)."""

    name = "locate"

    def _run(self, ctx: Context) -> Outcome:
        fid = ctx.args[0]
        reading = ctx.reading(fid)
        result = self.observe(ctx, reading, ctx.config.locate)
        return self.report(ctx, reading, result)

    def observe(self, ctx: Context, reading: FastenerReading, cfg: LocateConfig) -> LocateResult:
        """Run the camera loop from the reading's pose (or the drawing's) until the variance stop."""
        position, normal = self._start(ctx, reading)
        prior_std = cfg.prior_std if reading.pose_std_mm is None else max(reading.pose_std_mm * 1e-3, 0.0005)
        kalman = PoseKalman.from_prior(position, normal, prior_std, cfg.prior_normal_std)
        measurer = HeadMeasurer(
            ctx.models.detector, hex_size(reading.size), reading.kind.value, cfg.use_ransac, cfg.pixel_std
        )
        rng = np.random.default_rng(ctx.config.seed + int(ctx.backend.time() * 1000))
        mount: Pose | None = None
        views: list[HeadView] = []
        yaws: list[float] = []
        covered = False
        for k in range(cfg.max_views if cfg.use_kalman else 1):
            target = kalman.position if cfg.use_kalman or not views else position
            if mount is None:
                mount = measured_camera_mount(ctx.backend)
            # a small stand-off dither per view decorrelates the depth quantisation between views
            dither = cfg.standoff_dither * ((k % 3) - 1)
            standoff = viewing_distance(cfg, reading, ctx.memory.focal_px) + dither
            transit(ctx.guard, viewing_pose(target, kalman.normal, standoff, mount), approach=0.03)
            frame = calibrated(ctx.backend.camera_frame(*cfg.frame_size), cfg.pixel_offset)
            ctx.memory.focal_px = focal(frame.intrinsics)
            ctx.recorder.image("locate", frame)
            view = measurer.measure(frame, kalman.position, rng)
            record_detection(ctx.recorder, view, frame, measurer.dims)
            views.append(view)
            if not view.found or view.position is None or view.normal is None:
                break
            ctx.recorder.sample(
                view_x=float(view.position[0]), view_y=float(view.position[1]), view_z=float(view.position[2])
            )
            if view.cover_normal is not None and not covered:
                # the cover's RANSAC normal is the prior of the screw axis; tilt relative to it is
                # what the head-top fits of the following views can still correct
                kalman.state[3:] = view.cover_normal
                kalman.covariance[3:, 3:] = np.eye(3) * cfg.tilt_std**2
                covered = True
            noise = measurement_noise(view.planar_std, view.depth_std, view.normal_std, view.normal)
            kalman.update(np.concatenate([view.position, view.normal]), noise)
            if view.yaw is not None:
                yaws.append(view.yaw)
            if kalman.converged(cfg.stop_std) and len(views) >= 2:
                break
        if cfg.use_ransac:
            distance = viewing_distance(cfg, reading, ctx.memory.focal_px)
            self._fuse_drawing_height(ctx, reading, kalman, views, distance)
        yaw = periodic_mean(np.array(yaws)) if yaws else None
        return LocateResult(kalman, views, yaw)

    @staticmethod
    def _fuse_drawing_height(
        ctx: Context, reading: FastenerReading, kalman: PoseKalman, views: list[HeadView], distance: float
    ) -> None:
        """Fuse the head height from the drawing's cover plane plus the measured protrusion.

        The depth camera's scale error (about 1 % of distance) shifts a head's absolute depth by
        over a millimetre, but only scales its few-millimetre protrusion above the RANSAC cover
        plane; the drawing gives where that cover plane lies along the normal. The error is the
        same in every view, so the views' fused covariance, made of independent per-view noise,
        lacks it: it is added along the normal (``distance`` is the camera's) before the fusion.
        """
        protrusions = [v.protrusion for v in views if v.found and v.protrusion is not None]
        prior = next((p for p in ctx.backend.priors() if p.fastener_id == reading.fastener_id), None)
        if not protrusions or prior is None:
            return
        normal = kalman.normal
        nominal = np.asarray(prior.nominal_pose.position, dtype=np.float64)
        cover = float(nominal @ normal) - hex_size(reading.size).height(reading.kind.value)
        height = cover + float(np.median(protrusions))
        position = kalman.position + (height - float(kalman.position @ normal)) * normal
        kalman.covariance[:3, :3] += (DEPTH_SCALE_ERROR * distance) ** 2 * np.outer(normal, normal)
        noise = measurement_noise(1.0, DRAWING_HEIGHT_STD, 1.0, normal)
        kalman.update(np.concatenate([position, normal]), noise)

    def report(self, ctx: Context, reading: FastenerReading, result: LocateResult) -> Outcome:
        """Turn the loop's result into a reading: pose, its std, and whether the target is clear."""
        fid = reading.fastener_id
        obstruction = result.obstruction()
        obstacle = f"obstacle-{fid}"
        resting = float(result.kalman.normal[2]) >= RESTING
        pushable = obstruction >= OBSTRUCTED and resting
        if obstruction > SUSPECTED and resting:
            ctx.memory.obstacles[obstacle] = fid
        over = {name: 0.97 for name, under in ctx.memory.obstacles.items() if under == fid}
        if obstruction < OBSTRUCTED:
            over = {name: 0.03 for name in over}
        # the rule's probability stays for push's retry; groundings decide from the evidence
        clear = float(np.clip(1.0 - obstruction / OBSTRUCTED, 0.02, 0.98))
        # a new look: the pose search's bumps were measured against is replaced (BumpEvidence)
        sensed = reading.updated(clear_prob=clear, clearance_evidence=result.clearance(), bump_evidence=None)
        kalman = result.kalman
        if not result.seen and pushable:
            # the head is hidden: keep the drawing's estimate, good enough to push the obstacle off
            pose = pose_at(kalman.position, frame_from_normal(kalman.normal))
            hidden = sensed.updated(pose=pose, pose_std_mm=1.0, obstacle_probs=over)
            return self._located(ctx, hidden, f"head hidden under {obstacle}")
        if not result.seen and reading.pose is not None and (reading.pose_std_mm or 0.0) <= SEEN_STD_MM:
            # an earlier look saw the head and none of these views did: hidden from them (by what lies
            # over it, from where they stood), not gone. A sound M14 of a generated pack, seen by two
            # views and then by none of the next look's, was handed over as unreachable
            kept = sensed.updated(obstacle_probs=over, bump_evidence=reading.bump_evidence)
            why = f"no {reading.size} head seen by these views: the earlier pose kept"
            return self._located(ctx, kept, why)
        if not result.seen:
            missing = sensed.updated(
                fault=Fault.UNREACHABLE,
                fault_reason=f"{fid}: no {reading.size} head seen within the drawing's tolerance",
            )
            return Outcome(OutcomeStatus.FAILED, reason=missing.fault_reason, readings=(missing,))
        notes = ctx.memory.of(fid)
        protrusions = [v.protrusion for v in result.seen if v.protrusion is not None]
        notes.protrusion = float(np.median(protrusions)) if protrusions else None
        notes.yaw = result.yaw
        pose = pose_at(kalman.position, frame_from_normal(kalman.normal, result.yaw or 0.0))
        std_mm = kalman.position_std() * 1000.0
        located = sensed.updated(pose=pose, pose_std_mm=std_mm, obstacle_probs=over)
        return self._located(ctx, located, f"{len(result.seen)} view(s), σ={std_mm:.2f} mm")

    @staticmethod
    def _located(ctx: Context, reading: FastenerReading, reason: str) -> Outcome:
        """Return a located reading with the obstacles seen so far."""
        seen = tuple(sorted(ctx.memory.obstacles))
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(reading,), obstacles=seen)

    @staticmethod
    def _start(ctx: Context, reading: FastenerReading) -> tuple[FloatArray, FloatArray]:
        """Return the starting estimate: the last located pose, else the drawing's nominal pose."""
        pose = reading.pose
        if pose is None:
            prior = next(p for p in ctx.backend.priors() if p.fastener_id == reading.fastener_id)
            pose = prior.nominal_pose
        rot = rotation_matrix(pose.orientation)
        return np.asarray(pose.position, dtype=np.float64), np.asarray(rot[:, 2], dtype=np.float64)
