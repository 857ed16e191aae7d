"""The tool rack: every end effector the tool changer can mount and what each can turn.

One table, :data:`TOOL_RACK`, keyed by the PDDL tool constants of ``domain/disassembly.pddl``
(a test checks both ways). The planner's static ``(turns ?t ?f)`` facts are generated from it and
the drawing's expected torque (:func:`tools_for`); the simulator gives each spindle its rated
torque and the safety limits cap each spindle at it (``primitives/limit_table.py``). The figures
are of the order tool makers rate fixtured electric nutrunners at (torque classes of about 60,
120 and 500 N·m for the M8–M12, M12–M16 and M16–M24 joints of a vehicle line) and of the
parallel gripper's finger grip model (docs/robot-backend.md, "The tool rack").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from domain.iso_hex import hex_size


@dataclass(frozen=True)
class FingerGrip:
    """How much torque two finger pads give by friction on a nut's flats: τ ≈ μ·F·s.

    The grip force is what the rated torque needs with a margin, no more (above about 25 N the
    round fingers on a flat develop a lateral friction force the wrist guard reads as a stuck
    nut, sim/backend.py top), between a floor (below 15 N the lift test's 8 N could pull the
    fingers off the nut) and the gripper's most.
    """

    rated_torque: float = 0.3  # N·m a hand-tight nut needs (sim/backend.py top: 0.3 N·m at μ = 1)
    friction: float = 1.0  # μ of the finger pads on steel
    margin: float = 1.5  # 50 % over the rated torque turned M6 and M12 nuts, 25 % under slipped
    min_force: float = 15.0  # N
    max_force: float = 60.0  # N, the most the gripper squeezes with

    def force(self, size: str, expected_torque: float | None = None) -> float:
        """Return the grip force (N) for a nut of ``size`` the drawing expects to take ``expected_torque``.

        The margin is over what the nut needs: the drawing's torque when it gives one (a hand-tight
        M6 of 0.12 N·m then gets 18 N, not the 45 N that the rated torque would ask for and that
        trips the wrist guard), else the rated torque.
        """
        torque = self.rated_torque if expected_torque is None else min(self.rated_torque, expected_torque)
        needed = self.margin * torque / (self.friction * hex_size(size).s)
        return min(self.max_force, max(self.min_force, needed))

    def torque(self, size: str) -> float:
        """Return the torque (N·m) the fingers turn a nut of ``size`` with, the margin kept."""
        return self.friction * self.force(size) * hex_size(size).s / self.margin


FINGERS = FingerGrip()


@dataclass(frozen=True)
class RackTool:
    """One tool of the rack: its PDDL name, rated torque, sockets (ISO sizes) and the kinds it takes.

    ``spindle`` tools turn a socket (the socket path: mate, insert, unfasten with the spindle);
    the gripper turns a nut with its fingers (the finger path: explore, grasp, rotate–release).
    ``deep``: the sockets are deep, so the stud a nut sits on passes up inside them.
    """

    name: str
    torque: float  # N·m; for the fingers the most of any size (see FingerGrip)
    sizes: tuple[str, ...]
    kinds: tuple[str, ...]
    spindle: bool = True
    deep: bool = False
    source: str = ""

    def capacity(self, size: str) -> float:
        """Return the torque (N·m) this tool turns a fastener of ISO ``size`` with (0 without a socket)."""
        if size not in self.sizes:
            return 0.0
        return self.torque if self.spindle else FINGERS.torque(size)


_STANDARD = ("M4", "M5", "M6", "M8", "M10", "M12", "M14", "M16", "M20", "M24")
TOOL_RACK: Mapping[str, RackTool] = MappingProxyType({
    "nut-runner": RackTool(
        "nut-runner", 60.0, _STANDARD, ("screw",),
        source="the cell's 60 N·m spindle (neurosymbolic §III.A) with a 12-point socket per size",
    ),
    "high-torque-runner": RackTool(
        "high-torque-runner", 500.0, ("M14", "M16", "M20", "M24"), ("screw",),
        source="a 500 N·m class fixtured nutrunner, the class rated for M16–M24 joints: 1.5× the "
               "340 N·m breakaway of a torqued M24; with a 21 mm socket for the M14 (80 N·m), which "
               "no other spindle of the rack turns",
    ),
    "deep-socket-runner": RackTool(
        "deep-socket-runner", 120.0, _STANDARD, ("nut",), deep=True,
        source="a 120 N·m class nutrunner with deep 12-point sockets that clear the stud: torqued "
               "M10–M16 nuts (30–110 N·m breakaway)",
    ),
    "gripper": RackTool(
        "gripper", FINGERS.torque("M20"), _STANDARD, ("nut",), spindle=False,
        source="the parallel gripper's friction grip on two flats (FingerGrip)",
    ),
})
#: The tool of a kind when the drawing gives no torque (a hand-written state, a scripted cell).
DEFAULT_TOOL: Mapping[str, str] = MappingProxyType({"screw": "nut-runner", "nut": "gripper"})
SPINDLE_TOOLS = tuple(name for name, tool in TOOL_RACK.items() if tool.spindle)


def is_spindle(tool: str) -> bool:
    """Return whether ``tool`` turns a socket on a spindle (not fingers)."""
    entry = TOOL_RACK.get(str(tool))
    return entry is not None and entry.spindle


def capable_tools(kind: str, size: str, expected_torque: float | None) -> tuple[str, ...]:
    """Return, in rack order, the tools whose socket or fingers fit and whose torque covers the fastener."""
    if expected_torque is None:
        return (DEFAULT_TOOL[kind],)
    need = expected_torque * (1.0 - 1e-9)  # the fingers' 0.3 N·m is a product of rounded figures
    return tuple(t.name for t in TOOL_RACK.values() if kind in t.kinds and t.capacity(size) >= need)


def tools_for(
    kind: str, size: str, expected_torque: float | None, *, fingers_slipped: bool = False
) -> tuple[str, ...]:
    """Return the tools the planner may turn a fastener with: the ``(turns ?t ?f)`` facts.

    A nut whose expected torque the fingers give takes the finger path only (the tactile paper's
    path; no socket has to clear its stud); a torqued nut takes a deep socket. Empty when the
    torque is beyond every tool: the fastener is handed over before anything is tried.

    ``fingers_slipped``: the fingers have slipped round this nut (flats more slippery than the
    pads' rated friction, or a nut tighter than the drawing says). What the fingers give was then
    measured, not taken from the drawing, and the tools left are those with a socket, whose grip
    does not depend on friction.
    """
    if fingers_slipped and kind == "nut":
        capable = capable_tools(kind, size, expected_torque or 0.0)
        return tuple(t for t in capable if TOOL_RACK[t].spindle and size in TOOL_RACK[t].sizes)
    capable = capable_tools(kind, size, expected_torque)
    if kind == "nut" and "gripper" in capable:
        return ("gripper",)
    return capable


def beyond_every_tool(kind: str, size: str, expected_torque: float) -> str:
    """Return why no tool of the rack turns the fastener (the hand-over reason)."""
    fitting = [t for t in TOOL_RACK.values() if kind in t.kinds and size in t.sizes]
    if not fitting:
        return f"no tool of the rack takes an {size} {kind}"
    best = max(fitting, key=lambda t: t.capacity(size))
    return (
        f"expected {expected_torque:g} N·m breakaway is beyond every tool for an {size} {kind} "
        f"(at most {best.capacity(size):g} N·m, the {best.name})"
    )
