"""``unfasten bench …``: every benchmark, run by ``api.bench`` and printed by ``api.bench.report``.

The bench modules load the planner, the simulator and the service (and httpx, a dev extra), so
they are imported inside the commands: ``unfasten --help`` stays fast and starts without them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated

import typer

JsonOption = Annotated[bool, typer.Option("--json", help="print one JSON object")]


def _ints(text: str) -> list[int]:
    return [int(s) for s in text.split(",") if s.strip()]


def bench_planner(
    as_json: JsonOption = False,
    sizes: Annotated[str, typer.Option(help="comma-separated pack sizes")] = "1,16,64,128,256",
    seed: Annotated[int, typer.Option(help="pack seed")] = 7,
) -> None:
    """Per-replan latency (cold and warm median, p95) and memory of each engine, 1 to 256 fasteners."""
    from api.bench.planner import run_planner_bench
    from api.bench.report import print_report, progress_printer

    print_report(run_planner_bench(_ints(sizes), seed=seed, progress=progress_printer(not as_json)), as_json)


def bench_sim(as_json: JsonOption = False) -> None:
    """Steps/s and real-time factor during unfastening, RGB-D frame time, build time of each scenario."""
    from api.bench.report import print_report, progress_printer
    from api.bench.sim import run_sim_bench

    print_report(run_sim_bench(progress_printer(not as_json)), as_json)


def bench_api(
    as_json: JsonOption = False,
    seconds: Annotated[float, typer.Option(help="load duration per row", min=0.5)] = 3.0,
    clients: Annotated[str, typer.Option(help="comma-separated concurrent clients")] = "1,8,32",
    sizes: Annotated[str, typer.Option(help="comma-separated fastener counts")] = "4,16",
    workers: Annotated[int, typer.Option(help="server worker processes", min=1)] = 1,
    database: Annotated[
        str, typer.Option(help="the server's store: sqlite, postgres (local server) or a postgresql URL")
    ] = "sqlite",
) -> None:
    """Plan requests/s and p50/p99 latency at 1, 8 and 32 clients on loopback, beside in-process planning."""
    from api.bench.api_service import run_api_bench
    from api.bench.report import print_report, progress_printer
    from domain.errors import BenchError

    try:
        report = run_api_bench(
            _ints(clients), _ints(sizes), seconds, workers, progress_printer(not as_json), database=database
        )
    except BenchError as error:
        raise typer.BadParameter(str(error), param_hint="--database") from None
    print_report(report, as_json)


def bench_locate(
    n: Annotated[int, typer.Option("--n", min=1, help="random screws")] = 120,
    seed: Annotated[int, typer.Option(help="seed of the random screws")] = 0,
    grounding: Annotated[
        str, typer.Option(help="comma-separated grounding modes whose detector locates, side by side")
    ] = "geometric",
    as_json: JsonOption = False,
) -> None:
    """Table I: mean absolute pose error per pipeline configuration, and the insertion that follows."""
    from api.bench.report import print_report
    from api.bench.skills import run_locate_bench

    modes = _modes(grounding)
    print_report(run_locate_bench(n, seed, modes), as_json)


def _modes(grounding: str) -> list[str]:
    """Return the comma-separated grounding modes, or exit with a usage error on an unknown one."""
    from domain.errors import UnknownNameError, lookup
    from predicates.grounding import GROUNDING_MODES

    modes = [g for g in grounding.split(",") if g]
    try:
        for mode in modes:
            lookup({m: m for m in GROUNDING_MODES}, mode, "grounding mode")
    except UnknownNameError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    return modes


def bench_insert(
    n: Annotated[int, typer.Option("--n", min=1, help="insertions")] = 200,
    seed: Annotated[int, typer.Option(help="seed of the offsets")] = 0,
    grounding: Annotated[
        str,
        typer.Option(help="who decides the contact state: neural or geometric (-solo: no turn test)"),
    ] = "neural",
    as_json: JsonOption = False,
) -> None:
    """§IV.C: insertions from 2.5–9.5 mm off; success, re-inserts, and the probe's confusion matrix."""
    from api.bench.report import print_report
    from api.bench.skills import run_insert_bench

    print_report(run_insert_bench(n, seed, grounding), as_json)


def bench_pack(
    scenarios: Annotated[str, typer.Option(help="comma-separated library names (default: all)")] = "",
    grounding: Annotated[
        str, typer.Option(help="comma-separated grounding modes, side by side (neural, geometric)")
    ] = "neural",
    as_json: JsonOption = False,
) -> None:
    """Every library scenario through the loop: removed / handed over / wrongly reported per fault kind."""
    from api.bench.pack import run_pack_bench
    from api.bench.report import print_report, progress_printer

    names = [s for s in scenarios.split(",") if s]
    modes = _modes(grounding)
    print_report(run_pack_bench(names, progress_printer(not as_json), modes), as_json)


def bench_explore(
    trials: Annotated[int, typer.Option(help="nuts per size", min=1)] = 10,
    seed: Annotated[int, typer.Option(help="seed of the nuts' places, yaws and torques")] = 0,
    sizes: Annotated[str, typer.Option(help="comma-separated ISO sizes")] = "M5,M6,M8,M10,M12,M16,M20",
    as_json: JsonOption = False,
) -> None:
    """Tactile paper Table 2: M5–M20 hand-tight nuts explored, unfastened, sized, timed per phase."""
    from api.bench.explore import run_explore_bench
    from api.bench.report import print_report, progress_printer
    from domain.iso_hex import hex_size

    names = [hex_size(s).name for s in sizes.split(",") if s]
    print_report(run_explore_bench(trials, seed, names, progress=progress_printer(not as_json)), as_json)


SKILL_BENCHES: dict[str, Callable[..., None]] = {
    "locate": bench_locate,
    "insert": bench_insert,
    "explore": bench_explore,
    "pack": bench_pack,
}


def bench_predicates(
    n: Annotated[int, typer.Option("--n", min=10, help="held-out samples per model and condition")] = 400,
    seed: Annotated[int, typer.Option(help="seed of the held-out data (never used in training)")] = 1000,
    model: Annotated[str | None, typer.Option(help="only this model's rows")] = None,
    as_json: JsonOption = False,
) -> None:
    """Each grounding on fresh held-out data: accuracy, recall, ECE, abstention, ms per call."""
    from api.bench.predicates import run_predicates_bench
    from api.bench.report import print_report, progress_printer

    print_report(run_predicates_bench(n, seed, progress_printer(not as_json), model), as_json)


def bench_campaign(
    packs: Annotated[int, typer.Option(help="generated packs in the task set", min=1)] = 6,
    fasteners: Annotated[str, typer.Option(help="fasteners per pack, MIN-MAX")] = "3-3",
    seeds: Annotated[int, typer.Option(help="seeds per pack", min=1)] = 1,
    grounding: Annotated[str, typer.Option(help="predicate groundings: neural or geometric")] = "neural",
    as_json: JsonOption = False,
) -> None:
    """Campaign throughput on 1 and then 2 pool workers, and the speed-up (target ≥ 1.8×)."""
    from api.bench.report import print_report, progress_printer
    from api.campaign.scaling import run_scaling_bench
    from api.commands.campaign import fastener_range
    from domain.errors import UnknownNameError, lookup
    from predicates.grounding import GROUNDING_MODES

    try:
        lookup({m: m for m in GROUNDING_MODES}, grounding, "grounding mode")
        span = fastener_range(fasteners)
    except (UnknownNameError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from exc
    report = run_scaling_bench(packs, span, seeds, grounding, progress=progress_printer(not as_json))
    print_report(report, as_json)


def bench_safety(
    scenarios: Annotated[str, typer.Option(help="comma-separated library names (default: all)")] = "",
    generate: Annotated[int, typer.Option(help="generated packs of 4-8 fasteners", min=0)] = 4,
    seed: Annotated[int, typer.Option(help="run seed (and family seed of the generated packs)")] = 0,
    hard: Annotated[bool, typer.Option(help="also drive the bare cell into rigid things at speed")] = True,
    as_json: JsonOption = False,
) -> None:
    """Protective stops per skill, guarded and unguarded: peak over the limit and breach-to-stop time."""
    from api.bench.report import print_report, progress_printer
    from api.bench.safety import run_safety_bench

    names = [s for s in scenarios.split(",") if s]
    print_report(run_safety_bench(names, generate, seed, hard, progress_printer(not as_json)), as_json)


def bench_replay(
    passes: Annotated[int, typer.Option(help="passes over the golden traces (the first is cold)", min=2)] = 3,
    as_json: JsonOption = False,
) -> None:
    """Decision replay of every golden trace, cold and warm, in steps/s (target ≥ 200)."""
    from api.bench.decision_replay import run_replay_bench
    from api.bench.report import print_report, progress_printer

    print_report(run_replay_bench(passes, progress=progress_printer(not as_json)), as_json)


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add every benchmark to the bench group; the skill benches also as ``bench skills …``."""
    del app
    bench.command("planner")(bench_planner)
    bench.command("sim")(bench_sim)
    bench.command("api")(bench_api)
    bench.command("predicates")(bench_predicates)
    bench.command("campaign")(bench_campaign)
    bench.command("safety")(bench_safety)
    bench.command("replay")(bench_replay)
    skills = typer.Typer(help="The papers' skill experiments in simulation (locate, insert, pack).",
                         no_args_is_help=True)
    bench.add_typer(skills, name="skills")
    for name, command in SKILL_BENCHES.items():
        skills.command(name)(command)
        bench.command(name, hidden=True)(command)  # the names they had before the skills group
