"""``PyBulletBackend.socket_coupled``: the ground truth the skill benches score insertions with."""

from api.bench.reference_unfastening import seat, unfasten
from sim.backend import PyBulletBackend


def test_socket_couples_only_to_the_seated_fastener(m10: PyBulletBackend) -> None:
    assert not m10.socket_coupled("s1")
    assert seat(m10, "s1")
    assert m10.socket_coupled("s1")
    assert not m10.socket_coupled("s2")


def test_coupling_ends_when_the_fastener_is_free_and_comes_back_with_a_snapshot(m10: PyBulletBackend) -> None:
    seat(m10, "s1")
    with m10.snapshot():
        unfasten(m10, "s1")
        assert m10.truth().fasteners["s1"].removed
        assert not m10.socket_coupled("s1")
    assert m10.socket_coupled("s1")
