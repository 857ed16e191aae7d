"""The frozen configuration of the cell the skills drive: limits, tool geometry, sensing thresholds."""

from __future__ import annotations

from dataclasses import dataclass, field

from domain.executor import SafetyLimits
from domain.tool_rack import FINGERS, FingerGrip
from primitives.contact.contact_model import ContactThresholds


@dataclass(frozen=True)
class LocateConfig:
    """Camera loop of the locate skill (neurosymbolic §III.B, vision §2.1)."""

    standoff: float = 0.12  # m, camera to head top along the normal
    prior_std: float = 0.005  # m, P_0 position std (the drawing's error)
    prior_normal_std: float = 0.15
    stop_std: float = 0.00025  # m, stop when the position std is below this
    max_views: int = 6
    tilt_std: float = 0.05  # rad, prior std of a screw tilt relative to its cover
    standoff_dither: float = 0.0015  # m
    # a nut's top face is the ring between its stud and its flats (0.31–0.5 of the width across
    # flats); below about 20 px across flats that ring is a pixel or two wide and the stud's edge
    # fills it, so a small nut is viewed from nearer, no nearer than the depth camera's range allows
    nut_flats_px: float = 20.0
    min_standoff: float = 0.078  # m: a stud's top 4 mm nearer still lies beyond the 70 mm range
    pixel_std: float = 0.35  # px, centre measurement noise
    use_kalman: bool = True
    use_ransac: bool = True
    frame_size: tuple[int, int] = (320, 240)
    # principal-point correction (px) from calibrating the eye-in-hand camera: the sim's tiny
    # renderer draws rows one pixel above where the frame's intrinsics project them
    pixel_offset: tuple[float, float] = (0.0, -1.0)


@dataclass(frozen=True)
class NutRunnerConfig:
    """The nut-runner's compliant sleeve and socket (neurosymbolic §III.A)."""

    sleeve_stiffness: float = 2000.0  # N/m
    sleeve_preload: float = 3.0  # N
    sleeve_travel: float = 0.015  # m
    socket_clearance: float = 0.0002  # m, radial play of the 12-point socket's ribs
    rib_radius: float = 0.0006  # m, the socket's 12 ribs
    # the end plate behind the ribs reaches this far beyond their ring and is this thick: above
    # the ribs it is the socket's widest part, what meets a head's flank when the mouth is low
    plate_reach: float = 0.0018  # m
    plate_thickness: float = 0.003  # m
    socket_inset: float = 0.001  # m, the socket's end plate seats this far above the head's base
    approach: float = 0.015  # m, height above the head where insert starts
    contact_force: float = 10.0  # N, target sleeve force on contact (F*_z of eq. 8)
    descent_step: float = 0.0005  # m per insert step
    spin_speed: float = 12.57  # rad/s (120 rpm) while unfastening
    engage_speed: float = 1.5  # rad/s, slow turn that seats the 12-point socket
    engage_torque: float = 0.4  # N·m, torque limit of that turn
    probe_step: float = 0.001  # m, ±x/±y move of the active probe


@dataclass(frozen=True)
class CellConfig:
    """Everything the skills need to know about the cell."""

    limits: SafetyLimits = SafetyLimits()
    locate: LocateConfig = LocateConfig()
    nut_runner: NutRunnerConfig = NutRunnerConfig()
    contact: ContactThresholds = ContactThresholds()
    gripper_open: float = 0.06  # m, finger opening when released
    grip_force: float = FINGERS.max_force  # N, the most the gripper squeezes with
    # the fingers turn a nut by friction on two flats, s/2 from its axis: torque ≈ μ·F·s; the
    # grip model and its figures are the tool rack's (domain/tool_rack.py, FingerGrip), which the
    # planner's turns facts come from
    nut_torque: float = FINGERS.rated_torque  # N·m the fingers must turn
    finger_friction: float = FINGERS.friction  # μ of the finger pads on steel
    nut_grip_margin: float = FINGERS.margin
    min_nut_grip: float = FINGERS.min_force  # N: the lift test's 8 N must not pull the fingers off
    retry_radius: float = 0.01  # m, largest fumble / search radius
    theta_safety_deg: float = 360.0  # θ_s of the cooperated motion
    seed: int = 0
    extra: dict[str, float] = field(default_factory=dict)

    def nut_grip_force(self, size: str, expected_torque: float | None = None) -> float:
        """Return the grip force (N) for a nut of ISO ``size``: enough for :attr:`nut_torque`, no more.

        More squeeze is not free: above about 25 N the round fingers on a flat develop a lateral
        friction force (about 0.7 N per N of grip, sim/backend.py top) that the wrist's force guard
        of a turning stroke reads as a stuck nut.
        """
        grip = FingerGrip(
            self.nut_torque, self.finger_friction, self.nut_grip_margin, self.min_nut_grip, self.grip_force
        )
        return grip.force(size, expected_torque)
