"""mate: bring a nut-runner coaxial above a located fastener, socket ribs between its corners.

The planner chooses which nut-runner of the rack (args: tool, fastener; the tool is mounted);
``mate`` with the fastener alone aims the mounted one (benches and tests drive it so).

The aim is then checked from the eye-in-hand camera (target_aim of the
neurosymbolic paper): the head's measured centre is compared with the tool axis,
and the tool is re-aimed once when the offset is above the re-aim threshold.
"""

from __future__ import annotations

import numpy as np

from domain.iso_hex import hex_size
from domain.observation import Observation
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName
from primitives.contact.sleeve_contact import aligned_pose, geometry
from primitives.motion.approach import lateral_offset
from primitives.motion.transit import transit
from primitives.perception.camera_model import calibrated
from primitives.perception.detection_telemetry import record_detection
from primitives.perception.head_measurement import HeadMeasurer
from primitives.primitive import Context, Primitive

REAIM_MM = 0.8
AIM_LIMIT_MM = 1.5


class Mate(Primitive):
    """Aim the chosen nut-runner at the fastener and check the aim with the camera."""

    name = "mate"
    tool = ToolName.NUT_RUNNER
    arity = 2

    def run(self, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Run with (tool, fastener); a lone fastener is aimed at with the mounted tool."""
        if len(args) == 1:
            args = (self.backend.mounted_tool().value, args[0])
        return super().run(args, observation)

    def _run(self, ctx: Context) -> Outcome:
        mounted = ctx.backend.mounted_tool()
        if ctx.args[0] != mounted.value:
            return Outcome(OutcomeStatus.FAILED, reason=f"mate {ctx.args[0]}: the {mounted} is mounted")
        reading = ctx.reading(ctx.args[1])
        if reading.pose is None:
            return Outcome(OutcomeStatus.FAILED, reason=f"{reading.fastener_id} is not located")
        geo = geometry(ctx, reading)
        centre = geo.head_top
        cfg = ctx.config.nut_runner
        transit(ctx.guard, aligned_pose(ctx, geo, centre, cfg.approach))
        error = self._aim_error(ctx, reading.size, reading.kind.value, centre)
        note = ""
        if error is not None and float(np.linalg.norm(error)) * 1000 > REAIM_MM:
            first = error
            centre = centre + error
            ctx.guard.move(aligned_pose(ctx, geo, centre, cfg.approach), speed=0.02)
            error = self._aim_error(ctx, reading.size, reading.kind.value, centre)
            if error is not None and float(np.linalg.norm(error)) * 1000 > REAIM_MM:
                # the second view puts the head as far from where the first put it: one view cannot
                # place this head (a cable over part of a big head biased both, 1.4 and 4.4 mm, on a
                # generated pack's M20, while locate's fused views were 0.9 mm off); aim at the
                # located pose, whose σ stands, and let the socket's contact decide
                apart = float(np.linalg.norm(error)) * 1000
                centre = centre - first
                ctx.guard.move(aligned_pose(ctx, geo, centre, cfg.approach), speed=0.02)
                error = None
                note = (f"; the re-aim's view put the head {apart:.1f} mm from the first's:"
                        " aimed at the located pose")
        aim_mm = float(np.linalg.norm(error)) * 1000 if error is not None else (reading.pose_std_mm or 1.0)
        ctx.recorder.sample(aim_error_mm=aim_mm)
        updated = reading.updated(aim_error_mm=aim_mm)
        reason = f"aim error {aim_mm:.2f} mm{note}"
        if aim_mm > AIM_LIMIT_MM:
            return Outcome(OutcomeStatus.FAILED, reason=reason, readings=(updated,))
        return Outcome(OutcomeStatus.SUCCEEDED, reason=reason, readings=(updated,))

    def _aim_error(self, ctx: Context, size: str, kind: str, centre: np.ndarray) -> np.ndarray | None:
        """Return the head centre seen by the camera minus the tool axis point (world, m)."""
        cfg = ctx.config.locate
        frame = calibrated(ctx.backend.camera_frame(*cfg.frame_size), cfg.pixel_offset)
        ctx.recorder.image("mate", frame)
        measurer = HeadMeasurer(ctx.models.detector, hex_size(size), kind, use_ransac=False)
        view = measurer.measure(frame, centre, np.random.default_rng(ctx.config.seed))
        record_detection(ctx.recorder, view, frame, measurer.dims)
        if not view.found or view.position is None:
            return None
        return lateral_offset(ctx.backend.tool_pose(), view.position)
