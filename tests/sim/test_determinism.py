from api.bench.reference_unfastening import seat, unfasten
from sim.backend import PyBulletBackend
from sim.scenario import load_scenario
from sim.world import build_backend


def rollout(seed: int) -> list[str]:
    backend: PyBulletBackend = build_backend(load_scenario("m10_single"), seed)
    hashes = [backend.state_hash()]
    seat(backend, "s1")
    hashes.append(backend.state_hash())
    unfasten(backend, "s1")
    hashes.append(backend.state_hash())
    backend.close()
    return hashes


def test_same_seed_same_trajectory_different_seed_differs() -> None:
    first, again, other = rollout(5), rollout(5), rollout(6)
    assert first == again
    assert all(a != b for a, b in zip(first, other, strict=True))


def test_snapshot_restores_world_and_clock(m10: PyBulletBackend) -> None:
    seat(m10, "s1")
    before, clock = m10.state_hash(), m10.time()
    with m10.snapshot():
        unfasten(m10, "s1")
        assert m10.truth().fasteners["s1"].removed
    assert m10.time() == clock
    assert not m10.truth().fasteners["s1"].removed
    assert m10.state_hash() == before


def test_two_backends_coexist() -> None:
    a = build_backend(load_scenario("m10_single"), 1)
    b = build_backend(load_scenario("m10_single"), 1)
    seat(a, "s1")
    assert b.truth().tool_pose.position != a.truth().tool_pose.position
    assert a.state_hash() != b.state_hash()
    a.close()
    b.close()
