import math

import pytest

from domain.iso_hex import hex_size
from sim.pack_generator import PackRecipe, generate_pack, scenario_yaml, write_packs
from sim.scenario import FaultKind, load_scenario

PACKS = [generate_pack(3, i) for i in range(40)]


def test_the_same_seed_and_index_give_the_same_pack_and_others_differ():
    assert scenario_yaml(generate_pack(3, 5)) == scenario_yaml(PACKS[5])
    assert scenario_yaml(generate_pack(4, 5)) != scenario_yaml(PACKS[5])
    assert len({scenario_yaml(p) for p in PACKS}) == len(PACKS)


def test_packs_span_the_recipe():
    counts = [len(p.fasteners) for p in PACKS]
    assert min(counts) >= 4 and max(counts) <= 64 and max(counts) > 40
    assert {len(p.covers) for p in PACKS} == {1, 2, 3}
    assert any(c.normal != "+z" for p in PACKS for c in p.covers)
    kinds = {f.kind for p in PACKS for f in p.fasteners}
    sizes = {f.size for p in PACKS for f in p.fasteners}
    faults = {f.fault for p in PACKS for f in p.fasteners}
    assert kinds == {"screw", "nut"} and len(sizes) >= 5
    assert {FaultKind.NONE, FaultKind.SEIZED, FaultKind.STRIPPED, FaultKind.CROSS_THREADED} <= faults
    assert sum(len(p.obstacles) for p in PACKS) > 10


@pytest.mark.parametrize("pack", PACKS[:12], ids=lambda p: p.name)
def test_neighbours_keep_the_pitch_and_obstacles_lie_on_the_horizontal_cover(pack):
    for cover in pack.covers:
        on = [f for f in pack.fasteners if f.cover == cover.id]
        for i, a in enumerate(on):
            e = hex_size(a.size).e
            assert all(abs(x) <= s / 2 - e for x, s in zip(a.at, cover.size, strict=True))
            for b in on[i + 1 :]:
                gap = math.hypot(a.at[0] - b.at[0], a.at[1] - b.at[1])
                assert gap >= 2.5 * max(e, hex_size(b.size).e) - 1e-3
    covers = {c.id: c for c in pack.covers}
    for obstacle in pack.obstacles:
        assert covers[pack.fastener(obstacle.over).cover].normal == "+z"


def test_a_denser_recipe_packs_closer(tmp_path):
    dense = generate_pack(3, 0, PackRecipe(fasteners=(64, 64), planes=(1, 1), min_pitch=2.5))
    assert len(dense.fasteners) >= 40


def test_written_packs_are_ordinary_scenario_files(tmp_path):
    paths = write_packs(3, 9, tmp_path)
    for path in paths:
        loaded = load_scenario(path)
        assert loaded.name == path.stem
        assert loaded.model_dump() == generate_pack(9, int(path.stem[-4:])).model_dump()
