"""A scenario's light and friction: the schema, and what reaches the renderer and the bodies."""

from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest

from domain.errors import ScenarioError
from domain.geometry import Pose
from sim.backend import PyBulletBackend
from sim.camera import FAR, FOV_DEG, NEAR
from sim.pack import COVER_FRICTION, OBSTACLE_FRICTION
from sim.pack_generator import scenario_yaml
from sim.scenario import Friction, Lighting, Scenario, load_scenario, parse_scenario
from sim.thread_model import HEAD_FRICTION, PRISMATIC, REVOLUTE
from sim.world import build_backend

GOOD = """\
name: tiny
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
fasteners:
  - id: s1
    cover: top
    size: M10
"""
SIZE = (80, 60)
VIEW = Pose((0.0, -0.075, 0.3))  # the camera over the head of m10_single


def test_light_and_friction_are_read_and_left_out_when_not_given() -> None:
    scenario = parse_scenario(GOOD + "lighting:\n  ambient: 0.4\n  color: [1.0, 0.8, 0.6]\n"
                              "friction:\n  heads: 0.2\n")
    assert scenario.lighting == Lighting(ambient=0.4, color=(1.0, 0.8, 0.6))
    assert scenario.friction == Friction(heads=0.2)
    plain = parse_scenario(GOOD)
    assert plain.lighting is None and plain.friction == Friction()
    assert "lighting" not in plain.model_dump() and "friction" not in plain.model_dump_json()
    assert "lighting" not in scenario_yaml(plain) and "friction" not in scenario_yaml(plain)
    assert parse_scenario(scenario_yaml(scenario)) == scenario


@pytest.mark.parametrize(("extra", "field", "says"), [
    ("lighting:\n  ambient: 1.5\n", "lighting.ambient", "less than or equal to 1"),
    ("lighting:\n  color: [1.0, -0.1, 1.0]\n", "lighting.color[1]", "greater than or equal to 0"),
    ("lighting:\n  direction: [0, 0, 0]\n", "lighting.direction", "towards the light"),
    ("lighting:\n  ambient: 0.05\n  diffuse: 0.05\n  specular: 0.0\n", "lighting", "black frame"),
    ("lighting:\n  shadow: true\n", "lighting.shadow", "Extra inputs"),
    ("friction:\n  heads: 0.01\n", "friction.heads", "greater than or equal to 0.05"),
    ("friction:\n  covers: 3\n", "friction.covers", "less than or equal to 2"),
])
def test_bad_light_or_friction_names_the_field_and_what_is_allowed(extra: str, field: str, says: str) -> None:
    with pytest.raises(ScenarioError, match=says) as info:
        parse_scenario(GOOD + extra, source="x.yaml")
    assert info.value.field == field
    assert info.value.line is not None and info.value.line >= 9


@pytest.fixture(scope="module")
def m10_scenario() -> Scenario:
    return load_scenario("m10_single")


def _frame(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    backend = build_backend(scenario)
    try:
        backend.move_tool(VIEW, speed=0.5)
        frame = backend.camera_frame(*SIZE)
        return frame.rgb, frame.depth
    finally:
        backend.close()


def test_a_scenario_lit_differently_renders_differently_and_the_default_is_the_renderers(
    m10_scenario: Scenario,
) -> None:
    rgb, depth = _frame(m10_scenario)
    said = m10_scenario.model_copy(update={"lighting": Lighting()})  # the renderer's defaults, said
    dim = m10_scenario.model_copy(update={"lighting": Lighting(ambient=0.3, color=(1.0, 0.8, 0.8))})
    same_rgb, _ = _frame(said)
    dim_rgb, dim_depth = _frame(dim)
    assert np.array_equal(rgb, same_rgb)
    assert not np.array_equal(rgb, dim_rgb) and dim_rgb.mean() < rgb.mean() - 5
    assert np.array_equal(depth, dim_depth)  # light changes colour, not geometry or the noise draws


def test_the_default_render_is_the_plain_call_without_light(m10: PyBulletBackend) -> None:
    # the call before scenarios could light the camera: no light argument at all
    m10.move_tool(VIEW, speed=0.5)
    frame = m10.camera_frame(*SIZE)
    eye, orn = frame.camera_pose.position, frame.camera_pose.orientation
    r = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
    view = m10._p.computeViewMatrix(eye, (np.asarray(eye) + r[:, 2]).tolist(), (-r[:, 1]).tolist())
    proj = m10._p.computeProjectionMatrixFOV(FOV_DEG, SIZE[0] / SIZE[1], NEAR, FAR)
    rgba = m10._p.getCameraImage(*SIZE, view, proj, renderer=p.ER_TINY_RENDERER,
                                 flags=p.ER_NO_SEGMENTATION_MASK, shadow=0)[2]
    assert np.array_equal(frame.rgb, np.asarray(rgba, dtype=np.uint8).reshape(SIZE[1], SIZE[0], 4)[:, :, :3])


@pytest.fixture
def cable_over_two() -> Iterator[tuple[Scenario, PyBulletBackend, PyBulletBackend]]:
    scenario = load_scenario("cable_over_two")
    given = scenario.model_copy(update={"friction": Friction(covers=0.3, heads=0.25, obstacles=0.9)})
    plain, rubbed = build_backend(scenario), build_backend(given)
    yield scenario, plain, rubbed
    plain.close()
    rubbed.close()


def test_friction_from_the_scenario_reaches_the_bodies(cable_over_two) -> None:
    scenario, plain, rubbed = cable_over_two

    def lateral(backend: PyBulletBackend) -> list[float]:
        """Return the lateral friction of every cover, head link and obstacle, in that order."""
        world, client = backend.world, backend.world.client
        bodies = [(b, -1) for b in world.covers.values()]
        bodies += [(f.body, link) for f in world.fasteners.values() for link in (PRISMATIC, REVOLUTE)]
        bodies += [(b, -1) for b in world.obstacles.values()]
        return [client.getDynamicsInfo(body, link)[1] for body, link in bodies]

    covers, heads, obstacles = len(scenario.covers), 2 * len(scenario.fasteners), len(scenario.obstacles)
    assert obstacles and heads
    nominal = [COVER_FRICTION] * covers + [HEAD_FRICTION] * heads + [OBSTACLE_FRICTION] * obstacles
    assert lateral(plain) == pytest.approx(nominal)
    assert lateral(rubbed) == pytest.approx([0.3] * covers + [0.25] * heads + [0.9] * obstacles)
