from collections.abc import Iterator

import pytest

from sim.backend import PyBulletBackend
from sim.scenario import load_scenario
from sim.world import build_backend


@pytest.fixture
def m10() -> Iterator[PyBulletBackend]:
    backend = build_backend(load_scenario("m10_single"))
    yield backend
    backend.close()
