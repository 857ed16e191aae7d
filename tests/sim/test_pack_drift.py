"""Drifted packs: level 0 is today's generator byte for byte; higher levels move the conditions, seeded."""

import hashlib

import pytest

from domain.geometry import Pose
from sim.drift import FRICTION_RANGES
from sim.pack_generator import PackRecipe, generate_pack, scenario_yaml, write_packs
from sim.scenario import Friction, NoiseSpec, load_scenario
from sim.world import build_backend

#: sha256 of the YAML of packs 0-9 of families 0 and 3, as the generator wrote them before drift existed
TODAYS_PACKS = "4324c160f9c7b4f60667a9fb6377b2eb5cead0f1c7627bca457152d53b74b8d6"
SMALL = (4, 8)
DRIFTED = [generate_pack(7, i, PackRecipe(drift=1.0)) for i in range(12)]


def _digest(recipe: PackRecipe | None) -> str:
    text = "".join(scenario_yaml(generate_pack(s, i, recipe)) for s in (0, 3) for i in range(10))
    return hashlib.sha256(text.encode()).hexdigest()


def test_drift_zero_is_todays_generator_byte_for_byte() -> None:
    assert _digest(None) == TODAYS_PACKS
    assert _digest(PackRecipe(drift=0.0)) == TODAYS_PACKS
    nominal = generate_pack(7, 3)
    assert nominal.lighting is None and nominal.friction == Friction() and nominal.noise == NoiseSpec()
    assert "rift" not in nominal.name + nominal.description


def test_the_same_seed_gives_the_same_drifted_pack_and_other_seeds_or_levels_differ() -> None:
    recipe = PackRecipe(drift=0.6)
    assert scenario_yaml(generate_pack(7, 2, recipe)) == scenario_yaml(generate_pack(7, 2, recipe))
    assert scenario_yaml(generate_pack(8, 2, recipe)) != scenario_yaml(generate_pack(7, 2, recipe))
    further = PackRecipe(drift=0.7)
    assert scenario_yaml(generate_pack(7, 2, further)) != scenario_yaml(generate_pack(7, 2, recipe))


def test_a_drifted_pack_is_the_nominal_pack_under_other_conditions_and_says_so() -> None:
    for index, drifted in enumerate(DRIFTED[:6]):
        nominal = generate_pack(7, index)
        assert drifted.name == f"{nominal.name}-drift1"
        assert drifted.description.startswith(f"Generated pack {index} of family 7: {len(nominal.fasteners)}")
        assert "Drift 1: light from azimuth" in drifted.description
        assert drifted.fasteners == nominal.fasteners and drifted.seed == nominal.seed
        assert drifted.obstacles[: len(nominal.obstacles)] == nominal.obstacles
        assert drifted.lighting is not None and drifted.lighting != load_scenario("m10_single").lighting


def test_level_one_moves_every_condition_within_its_range() -> None:
    nominal = NoiseSpec()
    for pack in DRIFTED:
        light, noise = pack.lighting, pack.noise
        assert light is not None and light.brightness() > 0.3 and 0.35 <= light.ambient <= 0.85
        assert 1.5 - 1e-3 <= noise.depth_subpixel / nominal.depth_subpixel <= 3 + 1e-3
        assert 1.5 - 1e-2 <= noise.depth_bias / nominal.depth_bias <= 3 + 1e-2
        assert nominal.force_std <= noise.force_std <= 1.5 * nominal.force_std + 1e-3
        for name, (_, (low, high)) in FRICTION_RANGES.items():
            assert low <= getattr(pack.friction, name) <= high
        assert all(max(c.color[:3]) >= 0.35 - 1e-3 for c in pack.covers)
    assert len({p.covers[0].color for p in DRIFTED}) == len(DRIFTED)  # not only the blue-grey
    nominal_obstacles = sum(len(generate_pack(7, i).obstacles) for i in range(len(DRIFTED)))
    assert sum(len(p.obstacles) for p in DRIFTED) > 1.5 * nominal_obstacles


def test_a_lower_level_lies_between_the_nominal_and_level_one() -> None:
    half, full = generate_pack(7, 4, PackRecipe(drift=0.5)), DRIFTED[4]
    for name, (nominal, _) in FRICTION_RANGES.items():
        midway = (nominal + getattr(full.friction, name)) / 2
        assert getattr(half.friction, name) == pytest.approx(midway, abs=2e-3)
    assert half.lighting is not None and full.lighting is not None
    assert half.lighting.ambient == pytest.approx((0.6 + full.lighting.ambient) / 2, abs=2e-3)


def test_a_drift_outside_zero_to_one_is_refused() -> None:
    with pytest.raises(ValueError, match="outside 0…1"):
        PackRecipe(drift=1.5)


def test_written_drifted_packs_load_as_they_were_made(tmp_path) -> None:
    recipe = PackRecipe(fasteners=SMALL, drift=0.8)
    for path in write_packs(2, 5, tmp_path, recipe):
        assert path.stem.endswith("-drift0.8")
        assert load_scenario(path).model_dump() == generate_pack(5, int(path.stem[6:10]), recipe).model_dump()


@pytest.mark.parametrize("index", range(3))
def test_the_camera_still_sees_the_cover_under_a_level_one_light(index: int) -> None:
    pack = generate_pack(11, index, PackRecipe(fasteners=SMALL, drift=1.0))
    head = next(f for f in pack.fasteners if f.cover == "top")
    backend = build_backend(pack)
    try:
        backend.move_tool(Pose((head.at[0], head.at[1] - 0.075, 0.3)), speed=0.5)
        frame = backend.segmented_frame(80, 60)
        cover = frame.rgb[frame.segmentation == backend.world.covers["top"]]
    finally:
        backend.close()
    assert len(cover) > 1000
    assert cover.max(axis=1).mean() > 30 and frame.rgb.std() > 3  # neither black nor one flat colour
