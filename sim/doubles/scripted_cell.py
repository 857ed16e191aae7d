"""ScriptedCell: a seeded TEST DOUBLE of a robot cell that fakes skill outcomes at random rates.

It lets the planner loop run end to end without the simulator (unit tests, the
planner benchmark). It is not the product: the real skills live in the
``primitives/`` package and drive a ``RobotBackend``.
"""

from __future__ import annotations

from collections.abc import Callable, Set
from dataclasses import dataclass, field

import numpy as np

from domain.errors import lookup
from domain.evidence import (
    CLEARANCE_CROP,
    CLEARANCE_HALF_WIDTH,
    HEIGHT_STEP,
    ClearanceEvidence,
    ContactEvidence,
)
from domain.geometry import Pose
from domain.iso_hex import ISO_SIZES
from domain.observation import (
    ContactState,
    FastenerKind,
    FastenerReading,
    Fault,
    Observation,
    ToolReading,
)
from domain.outcome import Outcome, OutcomeStatus
from domain.robot_backend import ToolName

CONTACT_SLEEVE_FORCE = 12.0  # N the double reports after every contact reading, lost contact included
SOCKET_DEPTH, PROTRUSION = 0.0054, 0.0064  # m: an M10 head in the 12-point socket
# rad a socket that is not over the flats turns in the low-torque test (the whole test, as in the sim)
TURNS = (0.24, -0.478)
SEATED = 0.0005  # m the simulated rim sits below a state's nominal offset once pressed to F*
# Rim offset (m) of a sure probe per state.
RIM_OFFSET = {
    ContactState.SUCCESS: -SOCKET_DEPTH - SEATED,
    ContactState.PART: 0.0002,
    ContactState.LOST: -PROTRUSION - SEATED,
}
# An unsure probe, whatever the true state: the rim 3 mm below the head top (between a part clamp
# on the top and a sleeve beside the head) and a socket that turned two thirds as far as a free
# one, so that it may or may not have caught the flats. It says too little for any grounding.
AMBIGUOUS_RIM = -0.0030
AMBIGUOUS_TURN = 0.65
DURATION_S = {
    "change-tool": 8.0,
    "locate": 1.5,
    "push": 4.0,
    "mate": 1.0,
    "insert": 1.2,
    "probe": 0.8,
    "fumble": 1.5,
    "search": 2.0,
    "re-insert": 1.2,
    "explore": 2.5,
    "grasp": 1.0,
    "unfasten": 4.0,
    "deposit": 2.0,
    "retract": 0.8,
    "withdraw": 0.8,
    "release": 0.8,
    "hand-over": 0.5,
}


@dataclass(frozen=True)
class ScriptedRates:
    """Probabilities of each kind of trouble, drawn per fastener or per attempt."""

    partial_clamp: float = 0.3
    lost_contact: float = 0.15
    obstacle: float = 0.2
    seized: float = 0.05
    stripped: float = 0.05
    unsure_probe: float = 0.1
    fumble_success: float = 0.7
    reinsert_success: float = 0.8


@dataclass
class _Truth:
    reading: FastenerReading
    fault: Fault | None = None
    obstacle: str | None = None
    contact: ContactState = ContactState.INIT
    stubborn: bool = False  # fumble never succeeds (drives the budget to exhaustion)
    pose: Pose = field(default_factory=lambda: Pose((0.0, 0.0, 0.0)))


@dataclass
class _Cell:
    mounted: ToolName = ToolName.NUT_RUNNER
    committed: str | None = None
    holding: str | None = None
    clock: float = 0.0
    truths: dict[str, _Truth] = field(default_factory=dict)


class ScriptedCell:
    """An Executor whose actions succeed or fail at seeded rates (test double)."""

    def __init__(self, truths: dict[str, _Truth], rates: ScriptedRates, seed: int) -> None:
        self.rates = rates
        self.rng = np.random.default_rng(seed)
        self.cell = _Cell(truths=truths)
        self.handlers: dict[str, Callable[[tuple[str, ...]], Outcome]] = {
            "change-tool": self._change_tool,
            "locate": self._locate,
            "push": self._push,
            "mate": self._mate,
            "insert": self._insert,
            "probe": self._probe,
            "fumble": self._fumble,
            "search": self._search,
            "re-insert": self._reinsert,
            "explore": self._explore,
            "grasp": self._grasp,
            "unfasten": self._unfasten,
            "deposit": self._deposit,
            "retract": self._retract,
            "withdraw": self._retract,
            "release": self._retract,
            "hand-over": self._hand_over,
        }

    @classmethod
    def random_pack(
        cls,
        n: int,
        seed: int = 0,
        rates: ScriptedRates | None = None,
        faults: dict[str, Fault] | None = None,
        stubborn: Set[str] = frozenset(),
        nut_every: int = 4,
    ) -> ScriptedCell:
        """Make a pack of ``n`` fasteners (every ``nut_every``-th a nut) with seeded troubles."""
        rates = rates or ScriptedRates()
        rng = np.random.default_rng(seed)
        sizes = list(ISO_SIZES)
        truths: dict[str, _Truth] = {}
        for i in range(n):
            kind = FastenerKind.NUT if nut_every and i % nut_every == nut_every - 1 else FastenerKind.SCREW
            fid = f"{kind.value[0]}{i + 1}"
            size = sizes[int(rng.integers(1, 5))]
            reading = FastenerReading(fid, kind, size, engaged_length_mm=float(rng.uniform(6.0, 12.0)))
            fault = None
            draw = rng.random()
            if draw < rates.seized:
                fault = Fault.SEIZED
            elif draw < rates.seized + rates.stripped:
                fault = Fault.STRIPPED
            fault = (faults or {}).get(fid, fault)
            obstacle = f"o{i + 1}" if rng.random() < rates.obstacle else None
            pose = Pose((0.12 * (i % 8), 0.12 * (i // 8), 0.0))
            truths[fid] = _Truth(reading, fault, obstacle, stubborn=fid in stubborn, pose=pose)
        return cls(truths, rates, seed + 1)

    # Executor protocol
    def action_names(self) -> Set[str]:
        """Return the PDDL actions this double fakes."""
        return frozenset(self.handlers)

    def initial_observation(self) -> Observation:
        """Return what the cell knows before sensing: the pack drawing and the tool."""
        obstacles = tuple(sorted(t.obstacle for t in self.cell.truths.values() if t.obstacle))
        return Observation({fid: t.reading for fid, t in self.cell.truths.items()}, self._tool(), obstacles)

    def execute(self, action: str, args: tuple[str, ...], observation: Observation) -> Outcome:
        """Fake one action; advance the clock by its nominal duration."""
        handler = lookup(self.handlers, action, "action")
        self.cell.clock += DURATION_S[action]
        outcome = handler(args)
        return Outcome(
            outcome.status,
            outcome.reason,
            outcome.readings,
            self._tool(),
            outcome.obstacles,
            outcome.telemetry,
            DURATION_S[action],
        )

    def time(self) -> float:
        """Return the fake clock."""
        return self.cell.clock

    def truth(self, fastener: str) -> tuple[Fault | None, str | None]:
        """Return a fastener's hidden fault and obstacle (for tests)."""
        t = self.cell.truths[fastener]
        return t.fault, t.obstacle

    # helpers
    def _tool(self) -> ToolReading:
        return ToolReading(self.cell.mounted, self.cell.holding, 1.0, self.cell.committed)

    def _update(self, fid: str, **changes: object) -> Outcome:
        truth = self.cell.truths[fid]
        truth.reading = truth.reading.updated(**changes)
        return Outcome(OutcomeStatus.SUCCEEDED, readings=(truth.reading,))

    def _fail(self, why: str) -> Outcome:
        return Outcome(OutcomeStatus.FAILED, why)

    def _contact_reading(self, fid: str, state: ContactState, sure: bool) -> Outcome:
        self.cell.truths[fid].contact = state
        evidence = probe_evidence(state, sure)
        return self._update(
            fid, contact_evidence=evidence, sleeve_force=CONTACT_SLEEVE_FORCE, force_estimate=None
        )

    def _draw_contact(self) -> ContactState:
        draw = self.rng.random()
        if draw < self.rates.lost_contact:
            return ContactState.LOST
        if draw < self.rates.lost_contact + self.rates.partial_clamp:
            return ContactState.PART
        return ContactState.SUCCESS

    # handlers, one per PDDL action
    def _change_tool(self, args: tuple[str, ...]) -> Outcome:
        if self.cell.committed or self.cell.holding:
            return self._fail("tool is busy")
        self.cell.mounted = ToolName(args[1])
        return Outcome(OutcomeStatus.SUCCEEDED)

    def _locate(self, args: tuple[str, ...]) -> Outcome:
        t = self.cell.truths[args[0]]
        probs = {t.obstacle: 0.95} if t.obstacle else {}
        clear = 0.04 if t.obstacle else 0.97
        return self._update(
            args[0],
            pose=t.pose,
            pose_std_mm=0.3,
            clear_prob=clear,
            obstacle_probs=probs,
            clearance_evidence=clearance_crop(t.obstacle is not None),
        )

    def _push(self, args: tuple[str, ...]) -> Outcome:
        obstacle, fid = args
        t = self.cell.truths[fid]
        if t.obstacle == obstacle:
            t.obstacle = None
        return self._update(
            fid, clear_prob=0.97, obstacle_probs={obstacle: 0.03}, clearance_evidence=clearance_crop(False)
        )

    def _mate(self, args: tuple[str, ...]) -> Outcome:
        fid = args[-1]  # (tool, fastener)
        if self.cell.truths[fid].obstacle:
            return self._fail("obstacle over the screw")
        self.cell.committed = fid
        return self._update(fid, aim_error_mm=0.4)

    def _insert(self, args: tuple[str, ...]) -> Outcome:
        sure = self.rng.random() >= self.rates.unsure_probe
        return self._contact_reading(args[0], self._draw_contact(), sure)

    def _probe(self, args: tuple[str, ...]) -> Outcome:
        return self._contact_reading(args[0], self.cell.truths[args[0]].contact, True)

    def _fumble(self, args: tuple[str, ...]) -> Outcome:
        t = self.cell.truths[args[0]]
        ok = not t.stubborn and self.rng.random() < self.rates.fumble_success
        return self._contact_reading(args[0], ContactState.SUCCESS if ok else ContactState.PART, True)

    def _search(self, args: tuple[str, ...]) -> Outcome:
        self.cell.truths[args[0]].contact = ContactState.INIT
        return self._update(
            args[0], contact_evidence=None, sleeve_force=0.0, force_estimate=Pose((0.0, 0.0, 0.0))
        )

    def _reinsert(self, args: tuple[str, ...]) -> Outcome:
        ok = self.rng.random() < self.rates.reinsert_success
        return self._contact_reading(args[0], ContactState.SUCCESS if ok else ContactState.PART, True)

    def _explore(self, args: tuple[str, ...]) -> Outcome:
        self.cell.committed = args[0]
        return self._update(args[0], explored_std_mm=0.4)

    def _grasp(self, args: tuple[str, ...]) -> Outcome:
        return self._update(args[0], grasp_prob=0.97 if self.rng.random() < 0.9 else 0.1)

    def _unfasten(self, args: tuple[str, ...]) -> Outcome:
        t = self.cell.truths[args[0]]
        if t.fault is Fault.SEIZED:
            out = self._update(
                args[0],
                travel_mm=0.0,
                fault=Fault.SEIZED,
                fault_reason="seized: spindle torque at the 60 N·m limit with no travel",
            )
            return Outcome(OutcomeStatus.FAULT, out.readings[0].fault_reason, out.readings)
        if t.fault is Fault.STRIPPED:
            out = self._update(
                args[0],
                travel_mm=0.0,
                fault=Fault.STRIPPED,
                fault_reason="stripped: turned 8 revolutions without axial travel",
            )
            return Outcome(OutcomeStatus.FAULT, out.readings[0].fault_reason, out.readings)
        self.cell.holding = args[0]
        return self._update(
            args[0],
            travel_mm=t.reading.engaged_length_mm,
            contact_evidence=None,
            sleeve_force=0.0,
            grasp_prob=None,
            aim_error_mm=None,
        )

    def _deposit(self, args: tuple[str, ...]) -> Outcome:
        if self.cell.holding != args[0]:
            return self._fail(f"not holding {args[0]}")
        self.cell.holding = None
        self.cell.committed = None
        return self._update(args[0], in_bin=True)

    def _retract(self, args: tuple[str, ...]) -> Outcome:
        self.cell.committed = None
        return self._update(
            args[0],
            contact_evidence=None,
            sleeve_force=0.0,
            aim_error_mm=None,
            grasp_prob=None,
            force_estimate=None,
        )

    def _hand_over(self, args: tuple[str, ...]) -> Outcome:
        return self._update(args[0], handed_over=True)


def probe_evidence(state: ContactState, sure: bool) -> ContactEvidence:
    """Return the probe evidence a clean probe of ``state`` gives (the ambiguous one if not ``sure``).

    Clamped: the rim is down over the head and the socket does not turn; part clamp: the rim sits
    on the head top and the socket turns; lost: the rim is beside the head and turns. The values
    are the simulator's (an M10 probed at F*): the lateral moves neither stop nor shift the sleeve.
    An unsure probe is the same for every state (:data:`AMBIGUOUS_RIM`, :data:`AMBIGUOUS_TURN`):
    no grounding may decide it.
    """
    stalled = state is ContactState.SUCCESS
    turns = (0.0, 0.0) if stalled else TURNS
    if not sure:
        turns = (AMBIGUOUS_TURN * TURNS[0], AMBIGUOUS_TURN * TURNS[1])
    return ContactEvidence(
        rim_offset=RIM_OFFSET[state] if sure else AMBIGUOUS_RIM,
        lateral_rise=(0.0, 0.0, 0.0, 0.0),
        stopped=(False, False, False, False),
        sleeve_change=(0.0, 0.0, 0.0, 0.0),
        turn_angles=turns,
        socket_depth=SOCKET_DEPTH,
        protrusion=PROTRUSION,
    )


def clearance_crop(obstructed: bool) -> ClearanceEvidence:
    """Return the camera evidence of a clean view of an M10 head, with a cable across it if ``obstructed``.

    The head top is the zero of the crop's heights and the cover lies a head height below it; the
    cable (10 mm thick, 10 mm wide) lies across the centre and covers 42 % of the tool footprint.
    """
    cell = 2 * CLEARANCE_HALF_WIDTH / CLEARANCE_CROP
    steps = (np.arange(CLEARANCE_CROP) + 0.5) * cell - CLEARANCE_HALF_WIDTH
    x, y = np.meshgrid(steps, steps)
    head = np.hypot(x, y) <= 0.0085
    height = np.where(head, 0.0, -PROTRUSION)
    grey = np.where(head, 170, 90)
    if obstructed:
        cable = np.abs(x - y) / np.sqrt(2.0) <= 0.005
        height = np.where(cable, 0.010, height)
        grey = np.where(cable, 130, grey)
    codes = np.clip(np.rint(height / HEIGHT_STEP), -127, 127).astype(np.int8)
    return ClearanceEvidence(
        obstruction=0.42 if obstructed else 0.0,
        footprint_radius=0.015,
        head_found=not obstructed,
        height=codes.tobytes(),
        grey=grey.astype(np.uint8).tobytes(),
    )
