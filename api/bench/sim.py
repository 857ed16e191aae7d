"""The sim bench: steps/s and real-time factor unfastening, RGB-D frame time, scene build time."""

from __future__ import annotations

import time

from api.bench.bench_row import BenchRow
from api.bench.reference_unfastening import along_axis, seat, unfasten
from api.bench.report import BenchReport, Progress
from sim.scenario import library, load_scenario
from sim.world import build_backend

TITLE = "unfasten bench sim (PyBullet DIRECT, 1 ms steps, 100 solver iterations)"
TARGETS = (
    "targets: ≥ 10× real time per CPU second unfastening a pack16 fastener (≥ 5× alone); "
    "320×240 RGB-D frame ≤ 15 ms; 16-fastener scene ≤ 1 s"
)
PACK_RTF = 10.0  # × real time per CPU second, a fastener inside pack16
FRAME_MS = 15.0  # a noisy 320×240 RGB-D frame
SEED = 0  # of the unfastening worlds; the tour, camera and build rows use each scenario's own seed


def unfastening_rows(scenario: str, fastener_id: str, seed: int = SEED,
                     target: float | None = 5.0) -> list[BenchRow]:
    """Steps/s and real-time factor over the contact-rich part: seated socket to fastener free."""
    backend = build_backend(load_scenario(scenario), seed)
    seat(backend, fastener_id)
    steps0, sim0 = backend.physics_steps, backend.time()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    turns = unfasten(backend, fastener_id)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    steps, sim = backend.physics_steps - steps0, backend.time() - sim0
    removed = backend.truth().fasteners[fastener_id].removed
    backend.close()
    detail = f"{steps} steps, {sim:.2f} s sim, {turns:.2f} turns, {'free' if removed else 'NOT free'}"
    return [BenchRow("physics steps/s (unfastening)", f"{scenario}:{fastener_id}", steps / wall, "1/s",
                     detail=detail),
            BenchRow("real-time factor (unfastening)", f"{scenario}:{fastener_id}", sim / wall, "×", target,
                     at_least=True, detail=detail),
            BenchRow("real-time factor per CPU second", f"{scenario}:{fastener_id}", sim / max(cpu, 1e-9),
                     "×", target, at_least=True, detail="sim s / process CPU s (other load aside)")]


def tour_rows(scenario: str = "pack16") -> list[BenchRow]:
    """Wall seconds per fastener for the reference unfastening of every plain screw of a pack."""
    backend = build_backend(load_scenario(scenario))
    start, removed, tried = time.perf_counter(), 0, 0
    for spec in backend.world.scenario.fasteners:
        covered = backend.truth().fasteners[spec.id].obstacles_over
        if spec.kind != "screw" or spec.fault.value != "none" or covered:
            continue
        tried += 1
        seat(backend, spec.id)
        unfasten(backend, spec.id)
        removed += backend.deposit()
    wall = time.perf_counter() - start
    backend.close()
    return [BenchRow("wall per fastener (reference tour)", scenario, wall / max(tried, 1), "s", 3.0,
                     detail=f"{removed}/{tried} plain screws removed, seat + unfasten + deposit")]


def camera_rows(scenario: str = "pack16", frames: int = 10) -> list[BenchRow]:
    """Mean wall time of a noisy RGB-D frame at 320×240 and 640×480 looking at the pack."""
    backend = build_backend(load_scenario(scenario))
    target = backend.priors()[0].nominal_pose
    backend.move_tool(along_axis(target, 0.15), speed=0.3)
    rows = []
    for width, height, limit in ((320, 240, FRAME_MS), (640, 480, None)):
        backend.camera_frame(width, height)
        start = time.perf_counter()
        for _ in range(frames):
            backend.camera_frame(width, height)
        ms = (time.perf_counter() - start) / frames * 1e3
        rows.append(BenchRow(f"RGB-D frame {width}×{height}", scenario, ms, "ms", limit,
                             detail=f"mean of {frames}, tiny renderer"))
    backend.close()
    return rows


def build_rows() -> list[BenchRow]:
    """Wall seconds to build each library scenario (the 16-fastener pack must take ≤ 1 s)."""
    rows = []
    for name in library():
        scenario = load_scenario(name)
        start = time.perf_counter()
        backend = build_backend(scenario)
        wall = time.perf_counter() - start
        backend.close()
        count = len(scenario.fasteners)
        rows.append(BenchRow("scene build", name, wall, "s", 1.0 if count >= 16 else None,
                             detail=f"{count} fasteners, {len(scenario.obstacles)} obstacles"))
    return rows


def run_sim_bench(progress: Progress | None = None) -> BenchReport:
    """Run every sim speed measurement."""
    say = progress or (lambda _label: None)
    say("M10 unfastening (single screw)")
    rows = unfastening_rows("m10_single", "s1")
    say("M10 unfastening inside pack16")
    rows += unfastening_rows("pack16", "t1", target=PACK_RTF)
    say("M10 unfastening on the KUKA arm carrier")
    rows += unfastening_rows("m10_arm", "s1", target=None)[1:]
    say("reference tour of pack16")
    rows += tour_rows()
    say("camera frames")
    rows += camera_rows()
    say("scene builds")
    rows += build_rows()
    return BenchReport("sim", TITLE, tuple(rows), TARGETS, seed=SEED)
