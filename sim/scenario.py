"""Scenario files: the pydantic schema of a battery-pack world and its YAML loader.

A scenario says everything about a sim world (pack, covers, fasteners, faults,
obstacles, tools, noise, the camera's light, surface friction) plus one default seed.
Positions are metres in the world frame (z up), fastener lengths in millimetres (``_mm``), torques in N·m.
A bad file raises :class:`~domain.errors.ScenarioError` naming file, line and field.
"""

from __future__ import annotations

import math
from enum import StrEnum
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_serializer,
    model_validator,
)

from domain import frames
from domain.errors import ScenarioError, lookup, scenario_problem
from domain.iso_hex import ISO_SIZES, hex_size, pitch_problem

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Share = Annotated[float, Field(ge=0.0, le=1.0)]
#: A lateral friction coefficient between waxed steel (~0.05) and rubber on metal (~2)
FrictionCoefficient = Annotated[float, Field(ge=0.05, le=2.0)]
MAX_TILT_DEG = 30.0  # beyond this a fastener is not in its hole (and no tool could mate it)
# the 12-point socket's outer radius beyond half the head's corners: its rib ring and 3 rib radii
# (sim.shape_cache.socket_collision), rounded up
SOCKET_WALL = 0.003
RESTING_LEVEL = math.cos(math.radians(30.0))  # the steepest cover a cable or foam block stays on (μ 0.6)
#: The least brightness (share of full) the most lit surface may get: below it the camera sees black
MIN_BRIGHTNESS = 0.15

#: Default breakaway torque (N·m) of a torqued fastener, by size; running torque is 8% of it.
DEFAULT_BREAKAWAY = {
    "M4": 2.0, "M5": 4.0, "M6": 7.0, "M8": 15.0, "M10": 30.0, "M12": 50.0, "M14": 80.0, "M16": 110.0,
    "M20": 200.0, "M24": 340.0,
}
#: Default breakaway torque (N·m) of a hand-tight fastener (run down by hand, never torqued: the
#: library's hand-tight M8 nut), within the fingers' 0.3 N·m (domain/tool_rack.py); running a fifth.
HAND_TIGHT_BREAKAWAY = 0.15
HAND_TIGHT_RUNNING_SHARE = 0.2


class Strict(BaseModel):
    """Base of every scenario model: frozen, unknown fields rejected."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class FaultKind(StrEnum):
    """What is wrong with a fastener (ground truth; the planner must find out)."""

    NONE = "none"
    SEIZED = "seized"  # never breaks away
    STRIPPED = "stripped"  # turns without travel
    MISSING = "missing"  # in the drawing, not in the pack
    CROSS_THREADED = "cross-threaded"  # running torque far above nominal


class Physics(Strict):
    """Engine settings; the gear-coupled threads need 1 ms steps and 100 solver iterations to converge."""

    time_step: Positive = 0.001
    solver_iterations: Annotated[int, Field(ge=10, le=500)] = 100


class Tray(Strict):
    """The pack's base tray, a fixed box whose top face is at ``height``."""

    center: Vec2 = (0.0, 0.0)
    size: tuple[Positive, Positive] = (0.6, 0.4)
    height: Positive = 0.08


class Cover(Strict):
    """A module cover plate; ``normal`` is its outward face.

    ``+z`` is horizontal, ``±x``/``±y`` vertical, and any direction ``[x, y, z]`` a tilted plane
    (not facing down).
    """

    id: str
    center: Vec3
    normal: Literal["+z", "+x", "-x", "+y", "-y"] | Vec3 = "+z"
    size: tuple[Positive, Positive] = (0.3, 0.2)
    thickness: Positive = 0.004
    color: tuple[float, float, float, float] = (0.25, 0.35, 0.55, 1.0)


    @field_validator("normal")
    @classmethod
    def _reachable_normal(cls, value: str | Vec3) -> str | Vec3:
        if isinstance(value, str):
            return value
        length = math.sqrt(sum(c * c for c in value))
        if length < 1e-9:
            raise ValueError(f"normal {list(value)} has no direction")
        unit = (value[0] / length, value[1] / length, value[2] / length)
        if unit[2] < -1e-9:
            raise ValueError(f"normal {list(value)} faces down: the cell reaches covers from above and aside")
        return unit

    def level(self) -> float:
        """Return the cosine of the cover's tilt from level (1 horizontal, 0 vertical)."""
        return float(frames.cover_axes(self.normal)[2][2])


class FastenerSpec(Strict):
    """One hex screw or nut on a cover, at plate coordinates ``at`` (m) from the cover centre."""

    id: str
    kind: Literal["screw", "nut"] = "screw"
    size: str = "M10"
    pitch_mm: Positive | None = None  # a fine pitch of ISO 261 (None: the size's coarse pitch)
    cover: str
    at: Vec2 = (0.0, 0.0)
    tilt_deg: Vec2 = (0.0, 0.0)
    yaw_deg: float | None = None  # None: drawn from the seed
    hand: Literal["right", "left"] = "right"
    engaged_length_mm: Positive = 10.0
    initial_travel_mm: NonNegative = 0.0
    # how it was tightened, which gives its default torques: None is a screw's "torqued" and a
    # nut's "hand-tight" (a nut on a stud is run down by hand unless the drawing says torqued)
    tightening: Literal["torqued", "hand-tight"] | None = None
    breakaway_torque: Positive | None = None
    running_torque: Positive | None = None
    fault: FaultKind = FaultKind.NONE

    @field_validator("size")
    @classmethod
    def _known_size(cls, value: str) -> str:
        if value not in ISO_SIZES:
            raise ValueError(_unknown("ISO size", value, dict(ISO_SIZES)))
        return value

    @field_validator("pitch_mm")
    @classmethod
    def _iso_pitch(cls, value: float | None, info: ValidationInfo) -> float | None:
        size = str(info.data.get("size"))
        if value is not None and size in ISO_SIZES and (problem := pitch_problem(size, value)):
            raise ValueError(problem)
        return value

    @field_validator("tilt_deg")
    @classmethod
    def _tilt_in_reach(cls, value: Vec2) -> Vec2:
        if any(abs(t) > MAX_TILT_DEG for t in value):
            limit = f"±{MAX_TILT_DEG:g}°"
            raise ValueError(f"tilt {list(value)}° is beyond {limit}: such a fastener is not in its hole")
        return value

    def torqued(self) -> bool:
        """Return whether the fastener was torqued (not hand-tight): the kind's default if not said."""
        return (self.tightening or ("hand-tight" if self.kind == "nut" else "torqued")) == "torqued"

    def nominal_breakaway(self) -> float:
        """Return the breakaway torque (N·m) the drawing expects, whatever the fault."""
        if self.breakaway_torque is not None:
            return self.breakaway_torque
        return DEFAULT_BREAKAWAY[self.size] if self.torqued() else HAND_TIGHT_BREAKAWAY

    def breakaway(self) -> float:
        """Breakaway torque (N·m); infinite when seized."""
        if self.fault is FaultKind.SEIZED:
            return float("inf")
        return self.nominal_breakaway()

    def nominal_running(self) -> float:
        """Return the running torque (N·m) of a sound thread: given, or the tightening's default."""
        if self.running_torque is not None:
            return self.running_torque
        if self.torqued():
            return 0.08 * DEFAULT_BREAKAWAY[self.size]
        return HAND_TIGHT_RUNNING_SHARE * self.nominal_breakaway()

    def running(self) -> float:
        """Return the running (thread friction) torque in N·m; cross-threading multiplies it by 6."""
        base = self.nominal_running()
        return base * 6.0 if self.fault is FaultKind.CROSS_THREADED else base


class ObstacleSpec(Strict):
    """A pushable cable or foam block lying over fastener ``over``, or over several (a list).

    It rests on covers within 30° of level. Over several heads it lies at their mean, ``offset``
    from it, turned by ``yaw_deg``; without a yaw a cable lies along the line through its first
    and last head.
    """

    id: str
    kind: Literal["cable", "foam"]
    over: str | tuple[str, ...]
    offset: Vec2 = (0.0, 0.0)
    yaw_deg: float | None = None
    size: Vec3 = (0.04, 0.04, 0.02)  # foam: box; cable: (length, radius, unused)
    mass: Positive = 0.05

    @field_validator("over")
    @classmethod
    def _some_heads(cls, value: str | tuple[str, ...]) -> str | tuple[str, ...]:
        if not isinstance(value, str) and not value:
            raise ValueError("an obstacle lies over at least one fastener")
        return value

    @property
    def heads(self) -> tuple[str, ...]:
        """Return the ids of the fasteners the obstacle lies over."""
        return (self.over,) if isinstance(self.over, str) else self.over

    def reach(self) -> float:
        """Return how far (m) from its centre the obstacle reaches in the plane."""
        return max(self.size[0] / 2, self.size[1] if self.kind == "cable" else self.size[1] / 2)

    @field_validator("size")
    @classmethod
    def _real_size(cls, value: Vec3, info: ValidationInfo) -> Vec3:
        cable = info.data.get("kind") == "cable"
        needed = value[:2] if cable else value
        if any(v <= 0.0 for v in needed) or any(v < 0.0 for v in value):
            what = "length and radius" if cable else "all three sides"
            raise ValueError(f"size {list(value)} m: a {info.data.get('kind', 'obstacle')} needs {what} > 0")
        return value


class ToolSpec(Strict):
    """Tools: starting end effector (a tool of the rack, domain/tool_rack.py) and the sleeve spring."""

    start: Literal["nut-runner", "high-torque-runner", "deep-socket-runner", "gripper"] = "nut-runner"
    sleeve_stiffness: Positive = 2000.0  # N/m
    sleeve_damping: NonNegative = 20.0  # N·s/m
    sleeve_preload: NonNegative = 3.0  # N
    sleeve_travel: Positive = 0.015  # m
    start_position: Vec3 = (0.0, 0.0, 0.35)
    change_seconds: NonNegative = 6.0


class NoiseSpec(Strict):
    """Sensor noise and the drawing's error; every draw comes from the scenario seed."""

    force_std: NonNegative = 0.3  # N per axis, before the 100 Hz low-pass
    torque_std: NonNegative = 0.02  # N·m per axis
    spindle_torque_std: NonNegative = 0.05  # N·m
    depth_subpixel: NonNegative = 0.08
    depth_baseline: Positive = 0.05  # m
    depth_min_range: Positive = 0.07  # m
    depth_bias: NonNegative = 0.01  # fraction of distance
    prior_offset_mm: NonNegative = 3.0  # std of drawing vs truth per axis


class Lighting(Strict):
    """The light of the eye-in-hand camera's renderer (pybullet's TinyRenderer); defaults are its own.

    ``direction`` points from the scene towards the light (normalised by the renderer). A surface of
    colour c is drawn at c · ``color`` · (ambient + min(diffuse · cos θ + specular · …, 1 − ambient)),
    θ between its normal and the light (TinyRenderer.cpp's ``Shader::fragment``). The defaults are
    those of pybullet 3.2's TinyRendererVisualShapeConverter.cpp for a z-up world. The renderer's
    ``lightDistance`` and ``shadow`` are left out: in pybullet 3.2.7's DIRECT tiny renderer shadows
    change no pixel, and the distance only places the shadow map's light.
    """

    direction: Vec3 = (-50.0, 30.0, 100.0)
    color: tuple[Share, Share, Share] = (1.0, 1.0, 1.0)
    ambient: Share = 0.6
    diffuse: Share = 0.35
    specular: Share = 0.05

    @field_validator("direction")
    @classmethod
    def _some_direction(cls, value: Vec3) -> Vec3:
        if math.sqrt(sum(c * c for c in value)) < 1e-9:
            raise ValueError(f"direction {list(value)} has no direction: give a vector towards the light")
        return value

    @model_validator(mode="after")
    def _visible(self) -> Lighting:
        if (bright := self.brightness()) < MIN_BRIGHTNESS:
            raise ValueError(
                f"the most lit surface would be drawn at {bright:.2f} of full brightness (max colour × "
                f"(ambient + min(diffuse + specular, 1 − ambient))): the camera would see a black frame; "
                f"at least {MIN_BRIGHTNESS:g} is allowed (raise ambient, diffuse or color)")
        return self

    def brightness(self) -> float:
        """Return the share of full brightness of a white surface facing the light."""
        return max(self.color) * (self.ambient + min(self.diffuse + self.specular, 1.0 - self.ambient))

    def render_arguments(self) -> dict[str, Any]:
        """Return the keyword arguments of ``getCameraImage`` that set this light."""
        return {
            "lightDirection": list(self.direction), "lightColor": list(self.color),
            "lightAmbientCoeff": self.ambient, "lightDiffuseCoeff": self.diffuse,
            "lightSpecularCoeff": self.specular,
        }


class Friction(Strict):
    """Lateral friction of the pack's contacting surfaces; one left out keeps the body's own value.

    Bullet multiplies the coefficients of two bodies in contact (``btManifoldResult``'s combined
    friction), so a cable at 0.6 on a cover at 0.5 slides at 0.3.
    """

    covers: FrictionCoefficient | None = None  # cover plates: pybullet's default 0.5
    heads: FrictionCoefficient | None = None  # fastener heads and nuts: 0.4 (sim/thread_model.py)
    obstacles: FrictionCoefficient | None = None  # cables and foam blocks: 0.6 (sim/pack.py)


class Scenario(Strict):
    """A whole world: pack, fasteners, obstacles, tools, noise, light, friction and the default seed."""

    name: str
    description: str = ""
    seed: int = 0
    carrier: Literal["stage", "kuka"] = "stage"
    physics: Physics = Physics()
    tray: Tray = Tray()
    covers: tuple[Cover, ...] = Field(min_length=1)
    fasteners: tuple[FastenerSpec, ...] = Field(min_length=1)
    obstacles: tuple[ObstacleSpec, ...] = ()
    tool: ToolSpec = ToolSpec()
    noise: NoiseSpec = NoiseSpec()
    # None: no light is given to the renderer, its default (what the shipped models were trained on)
    lighting: Lighting | None = None
    friction: Friction = Friction()
    bin_position: Vec3 = (-0.45, 0.0, 0.05)
    source: str = Field(default="<scenario>", exclude=True)

    @model_serializer(mode="wrap")
    def _without_default_conditions(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Leave out an unset light and friction, so a scenario without them dumps and hashes as before.

        A campaign task's key and a run record's header hold the dump: existing stores and golden
        records keep theirs.
        """
        data: dict[str, Any] = handler(self)
        if self.lighting is None:
            data.pop("lighting", None)
        if self.friction == Friction():
            data.pop("friction", None)
        return data

    def fastener(self, fastener_id: str) -> FastenerSpec:
        """Return the spec of one fastener."""
        return lookup({f.id: f for f in self.fasteners}, fastener_id, "fastener")

    def cover(self, cover_id: str) -> Cover:
        """Return the spec of one cover."""
        return lookup({c.id: c for c in self.covers}, cover_id, "cover")


def library() -> tuple[str, ...]:
    """Return the names of the scenarios shipped in ``sim/scenarios/``."""
    folder = resources.files("sim") / "scenarios"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml")))


def load_scenario(path_or_name: str | Path) -> Scenario:
    """Load and validate a scenario file, or a library scenario by name (e.g. ``"pack16"``)."""
    path = Path(path_or_name)
    if path.suffix not in (".yaml", ".yml"):
        name = lookup({n: n for n in library()}, str(path_or_name), "scenario")
        text = (resources.files("sim") / "scenarios" / f"{name}.yaml").read_text()
        return parse_scenario(text, source=f"sim/scenarios/{name}.yaml")
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"cannot read: {exc.strerror}", source=str(path)) from exc
    return parse_scenario(text, source=str(path))


def parse_scenario(text: str, *, source: str = "<scenario>") -> Scenario:
    """Validate YAML ``text``; errors point at ``source``, the line and the dotted field."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        line = exc.problem_mark.line + 1 if exc.problem_mark is not None else None
        raise ScenarioError(f"not YAML: {exc.problem}", source=source, line=line) from exc
    except yaml.YAMLError as exc:  # e.g. ReaderError: a control character in the text
        line = text.count("\n", 0, getattr(exc, "position", 0)) + 1
        raise ScenarioError(f"not YAML: {exc}", source=source, line=line) from exc
    if not isinstance(data, dict):
        raise ScenarioError("top level must be a mapping", source=source, line=1)
    try:
        scenario = Scenario.model_validate({**data, "source": source})
    except ValidationError as exc:
        errors = exc.errors()
        # an invalid item also empties its list for pydantic ("at least 1 item"): report the item
        inner = [tuple(e["loc"]) for e in errors]
        errors = [e for e in errors if e["type"] != "too_short" or not _has_inner(tuple(e["loc"]), inner)]
        problems = [(tuple(e["loc"]), _message(e, root)) for e in errors]
        raise _error(problems, source, root) from exc
    problems = _reference_problems(scenario) + _physical_problems(scenario)
    if problems:
        raise _error(problems, source, root)
    return scenario


def _has_inner(loc: tuple[Any, ...], locs: list[tuple[Any, ...]]) -> bool:
    """Return whether some error lies inside ``loc`` (an item of the list at ``loc``)."""
    return any(len(other) > len(loc) and other[: len(loc)] == loc for other in locs)


def _message(error: Any, root: yaml.Node | None) -> str:
    """Return a validation error's message, with a hint where YAML read a word as a boolean."""
    message = str(error["msg"]).removeprefix("Value error, ")
    node = _node_at(root, tuple(error["loc"]))
    given = error.get("input")
    if not isinstance(node, yaml.ScalarNode):
        return message
    if isinstance(given, bool):
        message += f" (YAML reads {node.value!r} as a boolean: quote it, '{node.value}')"
    elif isinstance(given, int | float) and error.get("type") == "string_type":
        message += f" (YAML reads {node.value!r} as a number: quote it, '{node.value}', for a name)"
    return message


def _error(problems: list[tuple[tuple[Any, ...], str]], source: str, root: yaml.Node | None) -> ScenarioError:
    """Return one error that names every problem of the file, each with its line and field, in line order."""
    problems = sorted(problems, key=lambda p: _line_of(root, p[0]) or 0)
    (loc, message), rest = problems[0], problems[1:]
    more = [scenario_problem(m, source, _line_of(root, at), _dotted(at)) for at, m in rest]
    return ScenarioError(message, source=source, line=_line_of(root, loc), field=_dotted(loc), more=more)


def _physical_problems(scenario: Scenario) -> list[tuple[tuple[Any, ...], str]]:
    """Return what makes the pack impossible: overlapping heads, a thread already out, torques."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    for i, f in enumerate(scenario.fasteners):
        if f.initial_travel_mm >= f.engaged_length_mm:
            problems.append(((("fasteners", i, "initial_travel_mm")), (
                f"initial travel {f.initial_travel_mm:g} mm is not less than the engaged length "
                f"{f.engaged_length_mm:g} mm: {f.id} would already be off its thread")))
        running = f.nominal_running()
        if f.fault is not FaultKind.SEIZED and running >= f.breakaway():
            field = "running_torque" if f.running_torque is not None else "breakaway_torque"
            problems.append(((("fasteners", i, field)), (
                f"running torque {running:g} N·m is not below the breakaway {f.breakaway():g} N·m "
                "(a thread turns more easily once it has broken away; give both for a hand-tight one)")))
        for j, g in enumerate(scenario.fasteners[:i]):
            if g.cover != f.cover:
                continue
            gap = math.hypot(f.at[0] - g.at[0], f.at[1] - g.at[1])
            heads = (hex_size(f.size).e + hex_size(g.size).e) / 2
            socket = heads + SOCKET_WALL  # the socket over the larger head must clear the other head
            if gap < heads:
                problems.append(((("fasteners", i, "at")), (
                    f"{f.id} overlaps {g.id} (fasteners[{j}]): centres {gap * 1000:.1f} mm apart, "
                    f"their heads need {heads * 1000:.1f} mm")))
            elif gap < socket:
                problems.append(((("fasteners", i, "at")), (
                    f"{f.id} is {gap * 1000:.1f} mm from {g.id} (fasteners[{j}]): a socket over either "
                    f"would hit the other head (needs {socket * 1000:.1f} mm)")))
    fasteners = {f.id: f for f in scenario.fasteners}
    for i, o in enumerate(scenario.obstacles):
        under = [fasteners[h] for h in o.heads if h in fasteners]
        if len(under) != len(o.heads) or len({f.cover for f in under}) != 1:
            continue  # an unknown id, or heads on several covers: _reference_problems says which
        centre = [sum(f.at[k] for f in under) / len(under) + o.offset[k] for k in (0, 1)]
        for f in under:
            away = math.hypot(f.at[0] - centre[0], f.at[1] - centre[1])
            if away > o.reach() + hex_size(f.size).e / 2:
                problems.append(((("obstacles", i, "offset" if len(under) == 1 else "over")), (
                    f"{o.id} lies {away * 1000:.0f} mm from {f.id}: it touches nothing it is said to be "
                    f"over (it reaches {o.reach() * 1000:.0f} mm from its centre)")))
    return problems


def _reference_problems(scenario: Scenario) -> list[tuple[tuple[Any, ...], str]]:
    """Return every duplicate id and every reference to something that does not exist."""
    covers = {c.id: c for c in scenario.covers}
    fasteners = {f.id: f for f in scenario.fasteners}
    problems: list[tuple[tuple[Any, ...], str]] = []
    groups = {"covers": [c.id for c in scenario.covers], "fasteners": [f.id for f in scenario.fasteners],
              "obstacles": [o.id for o in scenario.obstacles]}
    for group, ids in groups.items():
        seen: set[str] = set()
        for i, item_id in enumerate(ids):
            if item_id in seen:
                problems.append(((group, i, "id"), f"duplicate id {item_id!r}"))
            seen.add(item_id)
    for i, f in enumerate(scenario.fasteners):
        if f.cover not in covers:
            problems.append((("fasteners", i, "cover"), _unknown("cover", f.cover, covers)))
        elif any(abs(a) > s / 2 for a, s in zip(f.at, covers[f.cover].size, strict=True)):
            problems.append((("fasteners", i, "at"), f"{f.at} lies outside cover {f.cover!r}"))
    for i, o in enumerate(scenario.obstacles):
        unknown = [h for h in o.heads if h not in fasteners]
        if unknown:
            problems.append((("obstacles", i, "over"), _unknown("fastener", unknown[0], fasteners)))
            continue
        on = {fasteners[h].cover for h in o.heads}
        if len(on) > 1:
            problems.append((("obstacles", i, "over"), (
                f"{o.id} is said to lie over fasteners on covers {sorted(on)}: an obstacle lies on one")))
        elif (cover := covers.get(on.pop())) is not None and cover.level() < RESTING_LEVEL:
            problems.append((("obstacles", i, "over"), (
                "obstacles can only lie on covers within 30° of level (a cable or foam block at friction "
                "0.6 slides off a steeper one)")))
    return problems


def _unknown(kind: str, name: str, known: dict[str, Any]) -> str:
    try:
        lookup(known, name, kind)
    except KeyError as exc:
        return str(exc)
    return ""


def _dotted(loc: tuple[Any, ...]) -> str:
    return ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in loc).replace(".[", "[")


def _node_at(node: yaml.Node | None, loc: tuple[Any, ...]) -> yaml.Node | None:
    """Return the YAML node at ``loc``, or None where the path leaves the document."""
    for part in loc:
        child: yaml.Node | None = None
        if isinstance(node, yaml.MappingNode):
            child = next((value for key, value in node.value if key.value == part), None)
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
            child = node.value[part]
        if child is None:
            return None
        node = child
    return node


def _line_of(node: yaml.Node | None, loc: tuple[Any, ...]) -> int | None:
    """Return the 1-based line of the YAML node at ``loc`` (or its nearest existing parent)."""
    if node is None:
        return None
    line = node.start_mark.line + 1
    for part in loc:
        child: yaml.Node | None = None
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if key.value == part:
                    child, line = value, key.start_mark.line + 1
                    break
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
            child = node.value[part]
            line = child.start_mark.line + 1
        if child is None:
            return line
        node = child
    return line
