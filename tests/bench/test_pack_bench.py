"""The pack bench's wall time per fastener: each fastener's own steps, and a share of the rest."""

from pathlib import Path

import pytest

from api.bench.pack import fastener_walls
from api.golden import GOLDEN_DIR, read_golden

PACK16 = Path(__file__).resolve().parents[2] / GOLDEN_DIR / "pack16-seed16.json"


def test_fastener_walls_add_up_to_the_run_and_follow_each_fasteners_steps():
    trace, _ = read_golden(PACK16)
    own = {f.id: 0.0 for f in trace.fasteners}
    for step in trace.steps:
        if step.fastener in own:
            own[step.fastener] += (step.plan_ms + step.dispatch_ms) / 1000
    wall = sum(own.values()) + 16.0  # 1 s of setup per fastener of the 16
    walls = fastener_walls(trace, wall)
    assert sum(walls.values()) == pytest.approx(wall)
    for fid, seconds in walls.items():
        assert seconds == pytest.approx(own[fid] + 1.0)
    # the recorded run spent longer on a nut (about 29 rotate-release strokes) than on a plain screw
    assert walls["n1"] > walls["t1"]
