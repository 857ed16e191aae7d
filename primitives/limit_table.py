"""The protective limits of every skill, each with its reason (docs/safety.md).

One table, keyed by PDDL action name: the contact force the wrist may see, the speed near the work,
and why. The spindle torque is the mounted tool's rated limit for every size (:data:`TOOL_TORQUE`,
one row per tool of the rack, keyed by the PDDL tool constants): a seized fastener is one that
does not turn at it (docs/safety.md, "Per size", says what a per-size torque cap would need). The
controller holds these at every control step (``RobotBackend.set_protective_limits``): its drives
push with half the force limit, and near the work it also keeps the speed below what a rigid
contact would turn into more than the limit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from domain.executor import SafetyLimits
from domain.protective_stop import ProtectiveLimits
from domain.tool_rack import TOOL_RACK


@dataclass(frozen=True)
class SkillLimit:
    """A skill's contact-force limit (N), its speeds near the work (m/s) and the reason for them.

    ``touch_speed`` caps the designed contacts (``SafetyGuard.touch``); ``speed`` every other move.
    """

    force: float
    speed: float
    reason: str
    touch_speed: float | None = None


FREE = SkillLimit(80.0, 0.25, "no designed contact: the cell's contact-force limit, free-space speed")
SLEEVE = SkillLimit(
    80.0, 0.03,
    "the sleeve meets the head at F*_z = 10 N (eq. 8) on a 2 kN/m spring; 80 N means the sleeve is "
    "bottomed on something rigid; 30 mm/s keeps the stage's impact under 40 N",
)

SKILL_LIMITS: Mapping[str, SkillLimit] = MappingProxyType({
    "change-tool": FREE,
    "locate": SkillLimit(30.0, 0.05, "camera views only: any contact is unplanned; stop at 30 N"),
    "mate": SkillLimit(30.0, 0.05, "aims above the head without touching it; stop at 30 N"),
    "push": SkillLimit(
        60.0, 0.02,
        "sweeps a cable or foam block off a head: a few newtons of friction; 60 N would dent the cover",
    ),
    "insert": SLEEVE,
    "probe": SLEEVE,
    "fumble": SLEEVE,
    "search": SLEEVE,
    "re-insert": SLEEVE,
    "unfasten": SkillLimit(
        80.0, 0.03, "the sleeve follows the head out; the thread's push on the socket stays below 40 N",
    ),
    "explore": SkillLimit(
        80.0, 0.02,
        "one closed finger touches the nut's flank at 4 N (tactile paper, Algorithm 1); two fingers "
        "meeting a held nut at 10 mm/s peaked at 85 N (bench safety): touches at most 5 mm/s",
        touch_speed=0.005,
    ),
    "grasp": SkillLimit(
        80.0, 0.02, "the wrist sees the squeeze of the grip (up to 60 N) on a nut a little off centre",
    ),
    "deposit": FREE,
    "retract": FREE,
    "withdraw": FREE,
    "release": FREE,
    "hand-over": FREE,
})

#: The spindle torque (N·m) each tool of the rack may apply: its rated torque (domain/tool_rack.py);
#: the gripper has no spindle (its limit is the grip force, ``SafetyLimits.grip_force``).
TOOL_TORQUE: Mapping[str, float] = MappingProxyType(
    {name: tool.torque if tool.spindle else 0.0 for name, tool in TOOL_RACK.items()}
)


def protective_limits(skill: str, cell: SafetyLimits, tool: str | None = None) -> ProtectiveLimits:
    """Return the limits ``skill`` runs under in a cell with limits ``cell``, ``tool`` mounted.

    The spindle torque is the lower of the tool's row and the cell's limit for that tool (the
    nut-runner's when ``tool`` is not given). A skill outside the table (a test's, an
    extension's) runs under the cell's own limits.
    """
    row = SKILL_LIMITS.get(skill, FREE)
    force = min(row.force, cell.contact_force)
    torque = cell.tool_torque
    if tool is not None and TOOL_TORQUE.get(str(tool), 0.0) > 0.0:
        torque = min(TOOL_TORQUE[str(tool)], cell.torque_of(tool))
    return ProtectiveLimits(
        force=force, sleeve=cell.contact_force, torque=torque, speed=row.speed, skill=skill,
        touch_speed=row.touch_speed or row.speed,
    )
