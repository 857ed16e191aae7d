"""Evidence: the raw sensor measurements a skill made, which ``predicates/`` turns into beliefs.

A skill never decides a predicate. It returns what it measured (forces, angles, crops), and a
grounding in ``predicates/`` (a torch model, or the geometric rule it replaces) turns that into
probabilities. Evidence is frozen and hashable, so a grounding may cache its answer per item.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Order of the four lateral probe moves in the tool frame (neurosymbolic paper §III.C).
PROBE_MOVES = ("+x", "-x", "+y", "-y")


@dataclass(frozen=True)
class ContactEvidence:
    """What the nut-runner's sleeve measured when the contact state was to be decided.

    The force window F(n) of eq. 6 (neurosymbolic paper) held still at contact: sleeve force
    ``window_fz`` and lateral wrist forces ``window_fx``/``window_fy`` (N; empty when the skill
    held no window). The active probe: ``rim_offset`` is the sleeve rim's height at contact
    minus the located head top (m, along the head normal); per move of :data:`PROBE_MOVES`,
    ``lateral_rise`` is the lateral force after the move minus before it (N), ``stopped``
    whether the force guard stopped the move, and ``sleeve_change`` the sleeve force after the
    move minus before the probe (N); ``turn_angles`` is how far a slow low-torque turn of the
    socket went each way (rad; a socket over the flats does not turn). ``socket_depth`` and
    ``protrusion`` (m) are the geometry the expected rim offsets come from.
    """

    rim_offset: float
    lateral_rise: tuple[float, float, float, float]
    stopped: tuple[bool, bool, bool, bool]
    sleeve_change: tuple[float, float, float, float]
    turn_angles: tuple[float, float]
    socket_depth: float
    protrusion: float
    window_fz: tuple[float, ...] = ()
    window_fx: tuple[float, ...] = ()
    window_fy: tuple[float, ...] = ()


@dataclass(frozen=True)
class ApproachEvidence:
    """Where a guarded descent onto a located head came to rest: target-clear by touch.

    The descent stops when the sleeve force reaches its contact threshold (a few newtons), so it
    feels whatever lies over the head before pressing on it. ``rim_offset`` is the sleeve rim's
    height at that contact above the located head top (m, along the head normal): at or below
    the top the rim reached the head (or the cover beside it) and nothing lay over the rim's
    circle; well above it the rim stood on something over the head. ``pose_std`` is the located
    pose's 1σ (m), ``protrusion`` the head's height above its cover (m).
    """

    rim_offset: float
    pose_std: float
    protrusion: float
    # the gripper's open fingers came down beside a nut's flats (grasp), not the socket over a head:
    # nothing is there for them to rest on, so ``rim_offset`` is how far above their grasp depth
    # the force guard stopped them (m), and any such stop is something lying beside the nut
    fingers: bool = False



@dataclass(frozen=True)
class BumpEvidence:
    """Where search's lateral bumps put the head against the located pose: located by force.

    Search (neurosymbolic paper, eq. 11 and eq. 12) slides the socket on the cover until its sleeve
    meets the head's flank and takes the head centre from the force's direction. ``offset`` is the
    distance in the cover plane from the located head top to that estimate (m), ``pose_std`` the
    located pose's 1σ when the bumps were felt (m), ``bumps`` how many contacts the estimate
    combines. A new look (locate) replaces the pose it was measured against, so it drops this.
    """

    offset: float
    pose_std: float
    bumps: int

#: Side (cells) of the square crop of :class:`ClearanceEvidence`, and its metric half-width (m).
CLEARANCE_CROP = 32
CLEARANCE_HALF_WIDTH = 0.024
#: Height step (m) of one unit of the crop's height codes; :data:`HOLE` marks a pixel without depth.
HEIGHT_STEP = 0.0005
HOLE = -128


@dataclass(frozen=True)
class ClearanceEvidence:
    """What the eye-in-hand camera saw around a head when target-clear was to be decided.

    The crop is :data:`CLEARANCE_CROP` × :data:`CLEARANCE_CROP` cells spanning
    ±``half_width`` (m) around the head-top centre in the image, row-major: ``height`` holds
    int8 codes of the height above the head-top plane along the optical axis in
    :data:`HEIGHT_STEP` units (:data:`HOLE` where the camera had no depth), ``grey`` the uint8
    grey level. ``obstruction`` is the fraction of the tool footprint (radius
    ``footprint_radius``, m, less a nut's stud of radius ``stud_radius``) with something
    above the head top as the camera measured it; ``head_found`` whether the detector found the
    head (if not, the crop is centred on the expected head), and ``depth_offset`` (m) how much
    closer to the camera the found head top is than the expected one (a block lying on the head
    can pass for it).
    """

    obstruction: float
    footprint_radius: float
    head_found: bool
    height: bytes = b""
    grey: bytes = b""
    stud_radius: float = 0.0
    depth_offset: float = 0.0
    half_width: float = CLEARANCE_HALF_WIDTH


@dataclass(frozen=True)
class ThreadEvidence:
    """What the spindle and the sleeve measured so far in one cooperated turn-off (vision paper §2.3).

    One sample per control cycle, oldest first: ``time`` (s since the spindle started), the
    spindle ``angle`` turned in the loosening sense (rad), its ``torque`` and ``speed`` (N·m,
    rad/s, magnitudes), the sleeve rim's axial ``travel`` out of the hole (m: tool retraction
    plus the sleeve's compression change), the ``sleeve_force`` (N) and the commanded
    ``retraction`` (m). The fastener as the skill knows it: thread ``pitch`` and the
    ``engaged_length`` θ_t was computed from (m), the spindle's ``torque_limit`` (N·m), the ISO
    ``size`` (e.g. "M10") and the sleeve's compression when the turn started (m). The vision
    paper's Fig. 23 plots the torque and angle series of one such turn.
    """

    time: tuple[float, ...]
    angle: tuple[float, ...]
    torque: tuple[float, ...]
    speed: tuple[float, ...]
    travel: tuple[float, ...]
    sleeve_force: tuple[float, ...]
    retraction: tuple[float, ...]
    pitch: float
    engaged_length: float
    torque_limit: float
    size: str
    start_compression: float

    def prefix(self, n: int) -> ThreadEvidence:
        """Return the evidence as it was after the first ``n`` samples."""
        return ThreadEvidence(
            self.time[:n], self.angle[:n], self.torque[:n], self.speed[:n], self.travel[:n],
            self.sleeve_force[:n], self.retraction[:n], self.pitch, self.engaged_length,
            self.torque_limit, self.size, self.start_compression,
        )
