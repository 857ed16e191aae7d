"""``unfasten bench explore``: the tactile paper's nut path measured, beside its Table 2.

Hand-tight nuts on studs (M5–M20: the paper's M10, M12, M16 and M20 and the small sizes packs
carry; the pack generator's breakaway and engaged length), one per world at a random place on
the cover with a random hex yaw, each taken through
locate → explore → grasp → unfasten → deposit by the cell's skills. What counts comes from the
simulator's truth, never from what the skills report:

* explore success — explore succeeded and put the nut's centre within :data:`CENTRE_TOLERANCE`
  and its flats within :data:`YAW_TOLERANCE` of the truth;
* unfasten success — after unfasten and deposit the nut is off its stud and in the bin (or still
  held by the fingers);
* size identified — the ISO size nearest the fitted width across flats (explore's own
  identification, no size prior) is the nut's;
* diameter error — |fitted width across flats − the nut's|;
* time per phase — simulated seconds of explore, and of unfasten as the paper times it (grasp
  and rotate–release together).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from api.bench.bench_row import BenchRow
from api.bench.report import BenchReport, Progress
from domain.frames import rotation_matrix, yaw_in_frame
from domain.geometry import Pose
from domain.iso_hex import hex_size
from primitives.perception.hex_pose import wrap_periodic
from primitives.perception.nut_contour import identify_nut
from primitives.robot_executor import RobotExecutor
from primitives.skills.explore import MAX_SIZE_ERROR
from sim.backend import PyBulletBackend
from sim.pack_generator import HAND_TIGHT_NUT, NUT_ENGAGED_MM
from sim.scenario import Cover, FastenerSpec, Scenario, ToolSpec
from sim.thread_model import ThreadState
from sim.world import build_backend

SIZES = ("M5", "M6", "M8", "M10", "M12", "M16", "M20")  # the paper measured M10–M20
OFFSET = 0.03  # m: the nut anywhere within ±30 mm of the cover's centre
CENTRE_TOLERANCE = 1.0  # mm of explored centre from the truth that still grasps two flats
YAW_TOLERANCE = math.radians(5.0)  # of the explored flats from the truth's, mod 60°
SUCCESS = 98.0  # % per size, explore and unfasten
MAX_DIAMETER_ERROR = 1.0  # mm
MAX_PHASE_SECONDS = 10.0  # simulated
# Table 2 of the tactile paper (failures of 10, mean seconds of the successful trials) and the
# mean diameter errors of §4.2, per size: explore failures, unfasten failures, mm, explore s, unfasten s
PAPER: dict[str, tuple[int, int, float, float, float]] = {
    "M10": (3, 2, 4.3, 37.0, 52.0),
    "M12": (2, 0, 3.2, 38.0, 53.0),
    "M16": (1, 0, 2.3, 42.0, 54.0),
    "M20": (0, 0, 3.8, 46.0, 54.0),
}


@dataclass(frozen=True)
class ExploreTrial:
    """One nut through the tactile path, judged by the simulator's truth."""

    size: str
    explored: bool
    unfastened: bool
    identified: str | None  # the ISO size of the fitted width (None: no width, or no ISO nut's)
    width_error_mm: float  # |fitted − true width across flats|; nan without a fit
    centre_error_mm: float
    yaw_error: float
    explore_seconds: float
    unfasten_seconds: float  # grasp and rotate–release, as the paper times unfastening
    reason: str


def nut_world(size: str, rng: np.random.Generator, index: int) -> Scenario:
    """Return a world of one hand-tight nut of ``size`` at a random place and yaw on the cover."""
    breakaway = float(rng.uniform(*HAND_TIGHT_NUT))
    nut = FastenerSpec(
        id="n1", kind="nut", size=size, cover="top",
        at=(float(rng.uniform(-OFFSET, OFFSET)), float(rng.uniform(-OFFSET, OFFSET))),
        yaw_deg=float(rng.uniform(0.0, 60.0)),
        engaged_length_mm=round(float(rng.uniform(*NUT_ENGAGED_MM)), 1),
        breakaway_torque=breakaway, running_torque=breakaway / 5,
    )
    top = Cover(id="top", center=(0.0, 0.0, 0.1), size=(0.3, 0.2))
    return Scenario(name=f"explore-{size}-{index}", seed=index, tool=ToolSpec(start="gripper"),
                    covers=(top,), fasteners=(nut,))


def explore_trials(sizes: Sequence[str], trials: int, seed: int,
                   progress: Progress | None = None) -> list[ExploreTrial]:
    """Run ``trials`` nuts of each size through the tactile path."""
    rng = np.random.default_rng(seed)
    done: list[ExploreTrial] = []
    for size in sizes:
        for k in range(trials):
            if progress is not None:
                progress(f"{size} trial {k + 1}/{trials}")
            done.append(_trial(nut_world(size, rng, seed * 1000 + len(done))))
    return done


def _trial(scenario: Scenario) -> ExploreTrial:
    backend = build_backend(scenario, scenario.seed)
    try:
        return _run(backend, scenario.fasteners[0].size)
    finally:
        backend.close()


def _run(backend: PyBulletBackend, size: str) -> ExploreTrial:
    executor = RobotExecutor(backend)
    obs = executor.initial_observation()
    nan = math.nan
    seconds = {"explore": 0.0, "grasp": 0.0, "unfasten": 0.0}
    explored, width, centre_error, yaw_error, reason = False, nan, nan, nan, ""
    for action in ("locate", "explore", "grasp", "unfasten", "deposit"):
        start = backend.time()
        out = executor.execute(action, ("n1",), obs)
        if action in seconds:
            seconds[action] = backend.time() - start
        obs = obs.with_readings(*out.readings)
        if action == "explore":
            series = out.telemetry.series.get("explore_width_mm", ())
            width = float(series[-1]) if len(series) else nan
            if out.ok:
                centre_error, yaw_error = _explore_error(backend, obs.fasteners["n1"].pose)
                explored = bool(centre_error <= CENTRE_TOLERANCE and yaw_error <= YAW_TOLERANCE)
        if not out.ok:
            reason = f"{action}: {out.reason}"
            break
    truth = backend.truth().fasteners["n1"]
    found = identify_nut(width * 1e-3, MAX_SIZE_ERROR) if math.isfinite(width) else None
    return ExploreTrial(
        size, explored, truth.state in (ThreadState.IN_BIN, ThreadState.HELD),
        found.name if found is not None else None, abs(width - hex_size(size).s * 1000), centre_error,
        yaw_error, seconds["explore"], seconds["grasp"] + seconds["unfasten"], reason,
    )


def _explore_error(backend: PyBulletBackend, pose: Pose | None) -> tuple[float, float]:
    """Return the explored centre's in-plane error (mm) and the flats' yaw error (rad, mod 60°)."""
    if pose is None:
        return math.nan, math.nan
    true = backend.truth().fasteners["n1"].pose
    rot = rotation_matrix(true.orientation)
    delta = rot.T @ (np.asarray(pose.position) - np.asarray(true.position)) * 1000
    normal = rot[:, 2]
    side_true = wrap_periodic(yaw_in_frame(rot[:, 0], normal) + math.pi / 2)
    side_est = yaw_in_frame(rotation_matrix(pose.orientation)[:, 0], normal)
    return float(np.hypot(delta[0], delta[1])), abs(wrap_periodic(side_est - side_true))


def run_explore_bench(trials: int = 10, seed: int = 0, sizes: Sequence[str] = SIZES,
                      progress: Progress | None = None) -> BenchReport:
    """Table 2 of the tactile paper in simulation: explore and unfasten success, size, error, time."""
    done = explore_trials(sizes, trials, seed, progress)
    rows: list[BenchRow] = []
    for size in sizes:
        rows += _size_rows(size, [t for t in done if t.size == size])
    title = (
        f"bench explore · {trials} hand-tight nuts per size · seed {seed} "
        "(tactile paper Table 2: explore 34/40, unfasten 38/40, diameter error 2.3–4.3 mm, "
        "37–46 s explore, 52–54 s unfasten)"
    )
    targets = (
        f"targets: explore and unfasten ≥ {SUCCESS:g}% per size, size identified 100%, "
        f"diameter error ≤ {MAX_DIAMETER_ERROR:g} mm, each phase ≤ {MAX_PHASE_SECONDS:g} s simulated"
    )
    return BenchReport("explore", title, tuple(rows), targets=targets, seed=seed, trials=trials)


def _share(flags: Sequence[bool]) -> float:
    return 100.0 * sum(flags) / len(flags) if flags else 0.0


def _mean(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _size_rows(size: str, trials: list[ExploreTrial]) -> list[BenchRow]:
    n = len(trials)
    measured = PAPER.get(size)

    def paper(text: str) -> str:
        """Return the paper's figure for this size, or that it has none (it measured M10–M20)."""
        return f"paper {text}" if measured is not None else "not in the paper"

    fail_e, fail_u, paper_mm, paper_e, paper_u = measured or (0, 0, math.nan, math.nan, math.nan)
    said_e, said_u = paper(f"{10 - fail_e}/10"), paper(f"{10 - fail_u}/10")
    said_mm, said_te, said_tu = paper(f"{paper_mm:g} mm"), paper(f"{paper_e:g} s"), paper(f"{paper_u:g} s")
    explored = [t.explored for t in trials]
    unfastened = [t.unfastened for t in trials]
    identified = [t.identified == size for t in trials]
    explore_s = _mean([t.explore_seconds for t in trials if t.explored])
    unfasten_s = _mean([t.unfasten_seconds for t in trials if t.unfastened])
    misses = sorted({t.reason for t in trials if t.reason})
    why = f"; {misses[0]}" if misses else ""
    return [
        BenchRow("explore success", size, _share(explored), "%", SUCCESS, at_least=True,
                 detail=f"{sum(explored)}/{n} ({said_e}){why}"),
        BenchRow("unfasten success", size, _share(unfastened), "%", SUCCESS, at_least=True,
                 detail=f"{sum(unfastened)}/{n} off the stud, in the bin ({said_u})"),
        BenchRow("size identified", size, _share(identified), "%", 100.0, at_least=True,
                 detail=f"{sum(identified)}/{n} from the fitted width, no size prior"),
        BenchRow("diameter error", size, _mean([t.width_error_mm for t in trials]), "mm", MAX_DIAMETER_ERROR,
                 detail=f"mean |fitted − true| across flats ({said_mm})"),
        BenchRow("centre error", size, _mean([t.centre_error_mm for t in trials]), "mm",
                 detail="mean in-plane, explored against true"),
        BenchRow("explore time", size, explore_s, "s", MAX_PHASE_SECONDS,
                 detail=f"mean simulated, successful trials ({said_te})"),
        BenchRow("unfasten time", size, unfasten_s, "s", MAX_PHASE_SECONDS,
                 detail=f"grasp + rotate–release, mean simulated, successful trials ({said_tu})"),
    ]
