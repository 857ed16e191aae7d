"""The wrist wrench reads a contact's friction on the right body, whichever bullet built first."""

from collections.abc import Iterator

import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from domain import frames
from sim.force_sensor import axial_torque, contact_wrench, friction_side

PUSH = 2.0  # N along +x, below the box's 5 N of sliding friction: it stays put
BOX_POINT = ((0.0, 0.0, 0.05), frames.IDENTITY)  # the box's centre
PLATE_POINT = ((0.0, 0.0, 0.0), frames.IDENTITY)  # the middle of the plate's top


@pytest.fixture
def client() -> Iterator[BulletClient]:
    c = BulletClient(connection_mode=pybullet.DIRECT)
    c.setGravity(0, 0, -10)
    yield c
    c.disconnect()


def _box_on_plate(c: BulletClient, plate_first: bool, refresh_plate: bool) -> tuple[int, int]:
    def plate() -> int:
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.5, 0.5, 0.05])
        return int(c.createMultiBody(0, shape, basePosition=[0, 0, -0.05]))

    def box() -> int:
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.05])
        return int(c.createMultiBody(1.0, shape, basePosition=[0, 0, 0.05]))

    first, second = (plate(), box()) if plate_first else (box(), plate())
    plate_id, box_id = (first, second) if plate_first else (second, first)
    if refresh_plate:  # a filter call rebuilds the plate's broadphase proxy: it is then the newer body
        far = c.createMultiBody(1.0, c.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.01),
                                basePosition=[3, 0, 0.05])
        c.setCollisionFilterPair(plate_id, far, -1, -1, 0)
    c.changeDynamics(box_id, -1, lateralFriction=0.5)
    for _ in range(200):
        c.applyExternalForce(box_id, -1, [PUSH, 0, 0], [0, 0, 0.05], pybullet.WORLD_FRAME)
        c.stepSimulation()
    return box_id, plate_id


@pytest.mark.parametrize("plate_first", [True, False])
@pytest.mark.parametrize("refresh_plate", [True, False])
def test_friction_on_the_asked_for_body_opposes_the_push_in_every_creation_order(
    client: BulletClient, plate_first: bool, refresh_plate: bool
) -> None:
    box, plate = _box_on_plate(client, plate_first, refresh_plate)
    on_box, touched = contact_wrench(client.getContactPoints(bodyA=box, bodyB=plate), BOX_POINT)
    assert touched == {plate}
    assert on_box[0] == pytest.approx(-PUSH, abs=0.05)  # the plate holds the box back
    assert on_box[2] == pytest.approx(10.0, abs=0.1)  # and carries its weight
    on_plate, _ = contact_wrench(client.getContactPoints(bodyA=plate, bodyB=box), PLATE_POINT)
    assert on_plate[0] == pytest.approx(PUSH, abs=0.05)
    sides = {friction_side(c) for c in client.getContactPoints(bodyA=box, bodyB=plate)}
    assert len(sides) == 1  # one manifold, one order


def test_the_axial_torque_on_a_body_is_the_negative_of_the_torque_on_the_tool(client: BulletClient) -> None:
    box, plate = _box_on_plate(client, plate_first=True, refresh_plate=False)
    client.applyExternalTorque(box, -1, [0, 0, 0.1], pybullet.WORLD_FRAME)  # below the 0.125 N·m it slides at
    client.stepSimulation()
    contacts = client.getContactPoints(bodyA=box, bodyB=plate)
    on_box, _ = contact_wrench(contacts, PLATE_POINT)
    assert axial_torque(contacts, plate, PLATE_POINT) == pytest.approx(-on_box[5], abs=1e-9)
