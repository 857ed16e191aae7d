"""Procedural battery packs: seeded scenario files nobody wrote by hand, for campaigns and benches.

A pack has a horizontal module cover and, by draw, one or two vertical side walls (1–3 planes);
4–64 fasteners of mixed ISO sizes, screws and nuts, placed by rejection sampling so that
neighbours keep at least ``min_pitch`` head diameters (across corners) between centres and
each head keeps one diameter to the plate's edge; small per-fastener tilts; faults (seized,
stripped, cross-threaded, missing, a loose thread) drawn by rates; cables and foam blocks on the
horizontal cover, a cable long enough to cross several heads. A recipe's ``drift`` moves the
light, depth and force noise, cover colours, clutter and friction away from the nominal cell
(:mod:`sim.drift`); at 0 nothing is drawn for it. Every draw comes from one ``numpy`` generator
seeded by (seed, index), so a pack is the same wherever it is made, and :func:`write_packs`
writes ordinary scenario YAML that :func:`~sim.scenario.load_scenario` reads.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from domain.iso_hex import hex_size
from sim.drift import DriftedConditions, draw_conditions
from sim.scenario import Cover, FastenerSpec, FaultKind, ObstacleSpec, Scenario, Tray, parse_scenario

TRAY = Tray(size=(0.6, 0.4), height=0.096)
TOP = Cover(id="top", center=(0.0, 0.0, 0.1), size=(0.56, 0.36))
WALL_COLOR = (0.3, 0.45, 0.5, 1.0)
WALLS = (
    Cover(id="side-x", center=(0.304, 0.0, 0.048), normal="+x", size=(0.36, 0.08), color=WALL_COLOR),
    Cover(id="side-y", center=(0.0, -0.204, 0.048), normal="-y", size=(0.52, 0.08), color=WALL_COLOR),
)
ENGAGED_DIAMETERS = (1.0, 1.6)  # engaged thread length of a screw, in nominal diameters
NUT_ENGAGED_MM = (5.0, 8.0)
HAND_TIGHT_NUT = (0.1, 0.3)  # N·m breakaway of a hand-tight nut; its running torque is a fifth
OBSTACLE_GAP = 0.003  # m between an obstacle a drift adds and the others (none may start interlocked)


@dataclass(frozen=True)
class PackRecipe:
    """The ranges and rates a generated pack is drawn from."""

    fasteners: tuple[int, int] = (4, 64)
    planes: tuple[int, int] = (1, 3)
    screw_sizes: tuple[str, ...] = ("M5", "M6", "M8", "M10", "M12")
    nut_sizes: tuple[str, ...] = ("M6", "M8", "M10", "M12")
    nut_share: float = 0.25
    min_pitch: float = 2.5  # head diameters (across corners) between neighbouring centres
    tilt_deg: float = 3.0  # largest tilt of a fastener relative to its cover
    obstacle_share: float = 0.15  # heads on the horizontal cover with an obstacle over them
    cable_share: float = 0.6  # of the obstacles, the cables (the rest foam blocks)
    fault_rates: Mapping[FaultKind, float] = field(
        default_factory=lambda: {
            FaultKind.SEIZED: 0.03,
            FaultKind.STRIPPED: 0.03,
            FaultKind.CROSS_THREADED: 0.02,
            FaultKind.MISSING: 0.02,
        }
    )
    loose_share: float = 0.05  # sound fasteners already turned partly out
    drift: float = 0.0  # 0 nominal … 1 light, noise, colours, clutter, friction well away (sim/drift.py)

    def __post_init__(self) -> None:
        """Refuse a drift level outside [0, 1]."""
        if not 0.0 <= self.drift <= 1.0:
            raise ValueError(f"drift {self.drift:g} is outside 0…1 (0 nominal conditions, 1 the farthest)")

    def as_dict(self) -> dict[str, object]:
        """Return the recipe as plain data (for a campaign's report)."""
        return {
            "fasteners": list(self.fasteners), "planes": list(self.planes),
            "screw_sizes": list(self.screw_sizes), "nut_sizes": list(self.nut_sizes),
            "nut_share": self.nut_share, "min_pitch": self.min_pitch, "tilt_deg": self.tilt_deg,
            "obstacle_share": self.obstacle_share, "cable_share": self.cable_share,
            "fault_rates": {k.value: v for k, v in self.fault_rates.items()}, "loose_share": self.loose_share,
            "drift": self.drift,
        }


@dataclass(frozen=True)
class _Slot:
    cover: Cover
    at: tuple[float, float]
    size: str
    kind: str


def generate_pack(seed: int, index: int = 0, recipe: PackRecipe | None = None) -> Scenario:
    """Return pack ``index`` of the family ``seed``: a valid scenario drawn from ``recipe``."""
    recipe = recipe or PackRecipe()
    rng = np.random.default_rng([seed, index])
    planes = int(rng.integers(recipe.planes[0], recipe.planes[1] + 1))
    covers = (TOP, *WALLS[: max(0, min(planes, 3) - 1)])
    wanted = int(rng.integers(recipe.fasteners[0], recipe.fasteners[1] + 1))
    slots = _place(rng, covers, wanted, recipe)
    fasteners = [_fastener(rng, k, slot, recipe) for k, slot in enumerate(slots)]
    obstacles = _obstacles(rng, fasteners, recipe)
    run_seed = int(rng.integers(0, 2**31 - 1))
    name = f"gen-{seed}-{index:04d}"
    drifted: dict[str, object] = {}
    note = ""
    if recipe.drift > 0.0:  # drawn after everything else: the nominal pack's own draws stay as they were
        conditions = draw_conditions(rng, recipe.drift, covers, recipe.obstacle_share)
        obstacles += _more_obstacles(rng, fasteners, obstacles, conditions, recipe)
        covers = conditions.covers
        name += f"-drift{recipe.drift:g}"
        drifted = {"lighting": conditions.lighting, "noise": conditions.noise,
                   "friction": conditions.friction}
        note = " " + conditions.describe()
    kinds = sum(f.kind == "nut" for f in fasteners)
    faults = sum(f.fault is not FaultKind.NONE for f in fasteners)
    description = (
        f"Generated pack {index} of family {seed}: {len(fasteners)} fasteners ({kinds} nuts) on "
        f"{len(covers)} plane(s), {len(obstacles)} obstacle(s), {faults} faulty.{note}"
    )
    scenario = Scenario.model_validate({
        "name": name, "description": description, "seed": run_seed, "tray": TRAY,
        "covers": covers, "fasteners": tuple(fasteners), "obstacles": tuple(obstacles), **drifted,
    })
    # an ordinary scenario file: what the loader accepts is what a campaign runs
    return parse_scenario(scenario_yaml(scenario), source=f"<generated {name}>")


def scenario_yaml(scenario: Scenario) -> str:
    """Return the scenario as the YAML of a scenario file."""
    data = scenario.model_dump(mode="json", exclude_defaults=True)
    data["name"] = scenario.name
    return yaml.dump(data, Dumper=_FlowLists, sort_keys=False, width=110)


class _FlowLists(yaml.SafeDumper):
    """Writes lists of numbers in flow style (``at: [0.1, -0.2]``), as the library's files do."""


def _represent_list(dumper: yaml.SafeDumper, data: list[object]) -> yaml.Node:
    flow = all(isinstance(v, int | float | str) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowLists.add_representer(list, _represent_list)


def write_packs(n: int, seed: int, directory: Path, recipe: PackRecipe | None = None) -> list[Path]:
    """Write packs 0…n−1 of family ``seed`` (at the recipe's drift) as scenario files into ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for index in range(n):
        scenario = generate_pack(seed, index, recipe)
        path = directory / f"{scenario.name}.yaml"
        path.write_text(scenario_yaml(scenario), encoding="utf-8")
        paths.append(path)
    return paths


def _place(
    rng: np.random.Generator, covers: tuple[Cover, ...], wanted: int, recipe: PackRecipe
) -> list[_Slot]:
    """Rejection-sample fastener positions per cover by area; keep the pitch and edge margins."""
    areas = np.array([c.size[0] * c.size[1] for c in covers])
    share = rng.multinomial(wanted, areas / areas.sum())
    slots: list[_Slot] = []
    for cover, count in zip(covers, share, strict=True):
        placed: list[_Slot] = []
        tries = 0
        while len(placed) < count and tries < 400 * max(int(count), 1):
            tries += 1
            kind = "nut" if rng.random() < recipe.nut_share else "screw"
            size = str(rng.choice(recipe.nut_sizes if kind == "nut" else recipe.screw_sizes))
            e = hex_size(size).e
            margin = e * 1.5
            half_u, half_v = cover.size[0] / 2 - margin, cover.size[1] / 2 - margin
            if half_u <= 0 or half_v <= 0:
                continue
            at = (float(rng.uniform(-half_u, half_u)), float(rng.uniform(-half_v, half_v)))
            if all(_apart(at, e, other, recipe.min_pitch) for other in placed):
                placed.append(_Slot(cover, (round(at[0], 4), round(at[1], 4)), size, kind))
        slots.extend(placed)
    return slots


def _apart(at: tuple[float, float], e: float, other: _Slot, pitch: float) -> bool:
    """Return whether a head of diameter ``e`` at ``at`` keeps ``pitch`` diameters from ``other``."""
    gap = pitch * max(e, hex_size(other.size).e)
    return math.hypot(at[0] - other.at[0], at[1] - other.at[1]) >= gap


def _fastener(rng: np.random.Generator, k: int, slot: _Slot, recipe: PackRecipe) -> FastenerSpec:
    """Draw one fastener's tilt, thread, torques and fault."""
    fault = FaultKind.NONE
    draw, edge = rng.random(), 0.0
    for kind, rate in recipe.fault_rates.items():
        edge += rate
        if draw < edge:
            fault = kind
            break
    diameter = float(slot.size[1:])
    prefix = "n" if slot.kind == "nut" else ("v" if slot.cover.normal != "+z" else "s")
    tilt = rng.uniform(-recipe.tilt_deg, recipe.tilt_deg, size=2)
    fields: dict[str, object] = {
        "id": f"{prefix}{k + 1}", "kind": slot.kind, "size": slot.size, "cover": slot.cover.id,
        "at": slot.at, "tilt_deg": (round(float(tilt[0]), 2), round(float(tilt[1]), 2)), "fault": fault,
    }
    if slot.kind == "nut":
        breakaway = float(rng.uniform(*HAND_TIGHT_NUT))
        fields.update(
            engaged_length_mm=round(float(rng.uniform(*NUT_ENGAGED_MM)), 1),
            breakaway_torque=round(breakaway, 3), running_torque=round(breakaway / 5, 3),
        )
    else:
        fields["engaged_length_mm"] = round(diameter * float(rng.uniform(*ENGAGED_DIAMETERS)), 1)
    if fault is FaultKind.NONE and rng.random() < recipe.loose_share:
        engaged = float(fields["engaged_length_mm"])  # type: ignore[arg-type]
        fields["initial_travel_mm"] = round(engaged * float(rng.uniform(0.1, 0.4)), 1)
    return FastenerSpec.model_validate(fields)


def _obstacles(
    rng: np.random.Generator, fasteners: list[FastenerSpec], recipe: PackRecipe
) -> list[ObstacleSpec]:
    """Lay cables and foam blocks over some heads of the horizontal cover."""
    top = [f for f in fasteners if f.cover == TOP.id and f.fault is not FaultKind.MISSING]
    chosen = [f for f in top if rng.random() < recipe.obstacle_share]
    return [_obstacle(rng, k, f, recipe) for k, f in enumerate(chosen)]


def _obstacle(rng: np.random.Generator, k: int, over: FastenerSpec, recipe: PackRecipe) -> ObstacleSpec:
    """Draw the ``k``-th cable or foam block, lying over one head."""
    if rng.random() < recipe.cable_share:
        length = float(rng.uniform(0.08, 0.2))  # long enough to cross a neighbour or two
        return ObstacleSpec(
            id=f"cable{k + 1}", kind="cable", over=over.id, yaw_deg=round(float(rng.uniform(0, 180)), 1),
            size=(round(length, 3), round(float(rng.uniform(0.004, 0.006)), 4), 0.0), mass=0.04,
        )
    side = float(rng.uniform(0.03, 0.05))
    return ObstacleSpec(
        id=f"foam{k + 1}", kind="foam", over=over.id,
        size=(round(side, 3), round(side, 3), round(float(rng.uniform(0.015, 0.025)), 3)), mass=0.02,
    )


def _more_obstacles(
    rng: np.random.Generator, fasteners: list[FastenerSpec], obstacles: list[ObstacleSpec],
    conditions: DriftedConditions, recipe: PackRecipe,
) -> list[ObstacleSpec]:
    """Lay more obstacles over free top-cover heads, up to the drift's share; none touching another."""
    covered = {h for o in obstacles for h in o.heads}
    top = [f for f in fasteners if f.cover == TOP.id and f.fault is not FaultKind.MISSING]
    free = [f for f in top if f.id not in covered]
    # of the heads the recipe left free, this share more gets one (so the expected share is the drift's)
    more = (conditions.obstacle_share - recipe.obstacle_share) / max(1e-9, 1.0 - recipe.obstacle_share)
    picks = rng.random(len(free)) < more
    heads = {f.id: f.at for f in fasteners}
    laid: list[ObstacleSpec] = []
    for f in (f for f, pick in zip(free, picks, strict=True) if pick):
        candidate = _obstacle(rng, len(obstacles) + len(laid), f, recipe)
        if all(_apart_from(candidate, other, heads) for other in (*obstacles, *laid)):
            laid.append(candidate)
    return laid


def _apart_from(a: ObstacleSpec, b: ObstacleSpec, heads: Mapping[str, tuple[float, float]]) -> bool:
    """Return whether two single-head obstacles' footprints on the top cover keep ``OBSTACLE_GAP``."""
    (pa, ra), (pb, rb) = _footprint(a, heads), _footprint(b, heads)
    gaps = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
    return bool(gaps.min() >= ra + rb + OBSTACLE_GAP)


def _footprint(o: ObstacleSpec, heads: Mapping[str, tuple[float, float]]) -> tuple[np.ndarray, float]:
    """Return points along the obstacle's axis (every 5 mm, plate coordinates) and its radius about them."""
    centre = np.asarray(heads[o.heads[0]]) + np.asarray(o.offset)
    if o.kind == "foam":  # a square block without yaw: its half diagonal about the centre
        return centre[None, :], math.hypot(o.size[0], o.size[1]) / 2
    angle = math.radians(o.yaw_deg or 0.0)
    along = np.linspace(-o.size[0] / 2, o.size[0] / 2, max(2, math.ceil(o.size[0] / 0.005) + 1))
    return centre + along[:, None] * np.array([math.cos(angle), math.sin(angle)]), o.size[1]
