"""The contact MDP on PyBullet physics: insert, fumble, search and re-insert from estimates mm off (§IV.C)."""

import numpy as np
import pytest

from api.bench.skill_trials import insert_trials, worlds
from domain.frames import rotation_matrix
from domain.geometry import Pose
from predicates.cross_validation import BumpRule
from primitives.robot_executor import RobotExecutor

pytestmark = pytest.mark.slow


def test_the_mdp_clamps_from_estimates_millimetres_off() -> None:
    # bench insert's first three trials of seed 0: an M5 6.9 mm off and two M12s 7.9 and 4.6 mm off
    trials = insert_trials(3, 0)
    assert [round(t.offset_mm, 1) for t in trials] == [6.9, 7.9, 4.6]
    assert all(t.succeeded for t in trials)


def test_search_puts_the_head_within_half_a_millimetre_from_the_sleeve_on_the_cover() -> None:
    world = worlds(1, 0)  # the generator owns the backend: closing it closes the physics
    backend, ids = next(world)
    try:
        fid = ids[0]  # an M5 on the top cover
        executor = RobotExecutor(backend)
        obs = executor.initial_observation()
        obs = obs.with_readings(*executor.execute("locate", (fid,), obs).readings)
        reading = obs.fasteners[fid]
        assert reading.pose is not None and reading.size == "M5"
        rot = rotation_matrix(reading.pose.orientation)
        # 12 mm off: beyond where the sleeve can rest on an M5 (10.2 mm), so it lands on the cover
        off = np.asarray(reading.pose.position) + 0.012 * (0.6 * rot[:, 0] + 0.8 * rot[:, 1])
        shifted = Pose((float(off[0]), float(off[1]), float(off[2])), reading.pose.orientation)
        obs = obs.with_readings(reading.updated(pose=shifted))
        obs = obs.with_readings(*executor.execute("insert", (fid,), obs).readings)
        assert not backend.socket_coupled(fid)
        out = executor.execute("search", (fid,), obs)
        assert out.ok, out.reason
        estimate = out.readings[0].force_estimate
        assert estimate is not None
        truth = backend.truth().fasteners[fid].pose
        true_rot = rotation_matrix(truth.orientation)
        error = true_rot.T @ (np.asarray(estimate.position) - np.asarray(truth.position))
        assert float(np.hypot(error[0], error[1])) < 0.0005, (out.reason, error * 1000)
        # the bumps contradict the (shifted) camera pose: located is held until a new look
        felt = out.readings[0].bump_evidence
        assert felt is not None and felt.offset == pytest.approx(0.012, abs=0.0005) and felt.bumps >= 1
        told = BumpRule().located(felt)
        assert told is not None and not told.value
        obs = obs.with_readings(*out.readings)
        executor.execute("retract", (fid,), obs)
        looked = executor.execute("locate", (fid,), obs)
        assert looked.ok and looked.readings[0].bump_evidence is None
    finally:
        world.close()


@pytest.mark.parametrize("index", [1, 4])  # an M12 and an M8 of seed 0's first world
def test_a_fumble_drops_the_socket_over_a_head_whose_yaw_no_view_saw(index: int) -> None:
    # locate saw no flats (as under a drifted light on a wall): the socket's angle is unknown, and
    # the one the spiral would hold puts its ribs on these heads' corners; swept at four angles
    # 7.5° apart, one lets it drop within the spiral's first turns
    world = worlds(10, 0)
    backend, ids = next(world)
    try:
        fid = ids[index]
        executor = RobotExecutor(backend)
        obs = executor.initial_observation()
        obs = obs.with_readings(*executor.execute("locate", (fid,), obs).readings)
        reading = obs.fasteners[fid]
        assert reading.pose is not None
        executor.memory.of(fid).yaw = None
        rot = rotation_matrix(reading.pose.orientation)
        off = np.asarray(reading.pose.position) + 0.0004 * rot[:, 0]
        shifted = Pose((float(off[0]), float(off[1]), float(off[2])), reading.pose.orientation)
        obs = obs.with_readings(reading.updated(pose=shifted))
        inserted = executor.execute("insert", (fid,), obs)
        assert not backend.socket_coupled(fid), inserted.reason  # 0.4 mm off: the rim on the head top
        obs = obs.with_readings(*inserted.readings)
        fumbled = executor.execute("fumble", (fid,), obs)
        assert backend.socket_coupled(fid), fumbled.reason
    finally:
        world.close()
