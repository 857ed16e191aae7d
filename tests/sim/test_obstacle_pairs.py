"""Collision pairs that cannot touch are filtered, and come back when an obstacle is moved near."""

import math

import pybullet

from sim.pack_generator import generate_pack
from sim.scenario import parse_scenario
from sim.world import SEPARATE_WITHIN, build_backend

CABLE_AND_A_FAR_HEAD = """\
name: cable_and_far_head
covers: [{id: top, center: [0.0, 0.0, 0.1], size: [0.4, 0.2]}]
fasteners:
  - {id: s1, size: M10, cover: top, at: [-0.1, 0.0], engaged_length_mm: 12.0}
  - {id: s2, size: M10, cover: top, at: [0.1, 0.0], engaged_length_mm: 12.0}
obstacles:
  - {id: cable1, kind: cable, over: [s1], size: [0.06, 0.005, 0.0], mass: 0.02}
"""


def test_an_obstacle_collides_with_the_heads_within_reach_and_meets_a_far_one_once_moved_there() -> None:
    backend = build_backend(parse_scenario(CABLE_AND_A_FAR_HEAD), 0)
    try:
        world, pairs, client = backend.world, backend._obstacle_pairs, backend._p
        cable, s1, s2 = world.obstacles["cable1"], world.fasteners["s1"], world.fasteners["s2"]
        assert pairs.enabled(cable, s1.body) and not pairs.enabled(cable, s2.body)
        top = s2.head_pose()[0]
        _, orientation = client.getBasePositionAndOrientation(cable)
        client.resetBasePositionAndOrientation(cable, (top[0], top[1], top[2] + 0.004), orientation)
        pairs.check_all()
        assert pairs.enabled(cable, s2.body) and not pairs.enabled(cable, s1.body)
        client.changeDynamics(cable, -1, activationState=pybullet.ACTIVATION_STATE_WAKE_UP)  # let it settle
        backend.step(0.3)
        (_, _, z), _ = client.getBasePositionAndOrientation(cable)
        assert z > top[2]  # it rests on the far head: the pair collides again
        assert any(c[2] == s2.body for c in client.getContactPoints(bodyA=cable))
    finally:
        backend.close()


def test_neighbouring_fasteners_of_a_dense_pack_are_kept_out_of_each_others_islands() -> None:
    scenario = generate_pack(0, 1)  # 58 fasteners at 2.5 head diameters
    backend = build_backend(scenario, 0)
    try:
        bodies = [f for f in backend.world.fasteners.values() if f.body >= 0]
        near = sum(
            1
            for k, a in enumerate(bodies)
            for b in bodies[k + 1:]
            if math.dist(a.frame[0], b.frame[0]) < SEPARATE_WITHIN
        )
        assert backend.world.separated == near > len(bodies)
    finally:
        backend.close()
