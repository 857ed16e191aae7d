from pathlib import Path

import pytest

from domain.errors import ScenarioError, UnknownNameError
from sim.scenario import DEFAULT_BREAKAWAY, FaultKind, library, load_scenario, parse_scenario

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


def test_library_scenarios_all_validate() -> None:
    names = library()
    assert len(names) >= 12
    for name in names:
        assert load_scenario(name).name == name


def test_typo_field_names_file_line_and_field(tmp_path: Path) -> None:
    path = tmp_path / "typo.yaml"
    path.write_text(GOOD.replace("    size: M10", "    sise: M10"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert err.source == str(path)
    assert err.line == 8
    assert err.field == "fasteners[0].sise"
    assert f"{path}:8" in str(err)


def test_bad_value_points_at_its_line() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(GOOD.replace("center: [0.0, 0.0, 0.1]", "center: [0.0, oops, 0.1]"), source="x.yaml")
    assert info.value.line == 4
    assert info.value.field.startswith("covers[0].center")


def test_unknown_size_and_reference_suggest_names() -> None:
    with pytest.raises(ScenarioError, match="did you mean .*'M10'"):
        parse_scenario(GOOD.replace("size: M10", "size: m10"))
    with pytest.raises(ScenarioError) as info:
        parse_scenario(GOOD.replace("cover: top", "cover: tpo"))
    assert info.value.field == "fasteners[0].cover"
    assert info.value.line == 7
    assert "did you mean 'top'" in str(info.value)


def test_unknown_library_name() -> None:
    with pytest.raises(UnknownNameError, match="pack16"):
        load_scenario("pack61")


def test_pack16_has_every_fault_two_planes_nuts_and_obstacles() -> None:
    pack = load_scenario("pack16")
    assert len(pack.fasteners) == 16
    assert {c.normal == "+z" for c in pack.covers} == {True, False}
    assert {f.fault for f in pack.fasteners} == set(FaultKind)
    assert any(f.kind == "nut" for f in pack.fasteners)
    assert {o.kind for o in pack.obstacles} == {"cable", "foam"}


def test_control_character_is_a_scenario_error_with_its_line():
    from domain.errors import ScenarioError
    from sim.scenario import parse_scenario

    with pytest.raises(ScenarioError) as info:
        parse_scenario("name: x\nseed: 1\nbad: \x07\n", source="ctl.yaml")
    assert "ctl.yaml:3" in str(info.value) and "not YAML" in str(info.value)


IMPOSSIBLE = """\
name: impossible
covers:
  - {id: top, center: [0, 0, 0.1]}
fasteners:
  - {id: s1, cover: top, size: M10}
  - {id: s2, cover: top, size: M10, at: [0.001, 0.0]}
  - {id: s3, cover: top, size: M8, at: [0.1, 0.0], initial_travel_mm: 12, engaged_length_mm: 10}
  - {id: s4, cover: top, at: [-0.1, 0.0], running_torque: 40, breakaway_torque: 30}
"""


def test_an_impossible_pack_is_refused_with_every_problem_on_its_line() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(IMPOSSIBLE, source="imp.yaml")
    problems = info.value.problems
    assert len(problems) == 3 and str(info.value).startswith("3 problems:")
    assert problems[0].startswith("imp.yaml:6 (field fasteners[1].at): s2 overlaps s1")
    assert "imp.yaml:7 (field fasteners[2].initial_travel_mm)" in problems[1]
    assert "off its thread" in problems[1]
    assert "imp.yaml:8 (field fasteners[3].running_torque)" in problems[2]


@pytest.mark.parametrize(
    "change, field, words",
    [
        ("{id: s1, cover: top, size: M10}", "fasteners[0].tilt_deg", "beyond ±30°"),
        ("{id: s1, cover: top, size: M10}", "obstacles[0].size", "needs all three sides > 0"),
    ],
)
def test_schema_problems_are_all_reported(change: str, field: str, words: str) -> None:
    text = GOOD.replace("    size: M10", "    size: M10\n    tilt_deg: [80, 0]") + (
        "obstacles:\n  - {id: f1, kind: foam, over: s1, size: [-0.01, 0.02, -0.01]}\n"
        "  - {id: c1, kind: cable, over: s1, size: [0.1, -0.005, 0]}\n"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="s.yaml")
    assert len(info.value.problems) == 3  # the tilt, the foam and the cable, not only the first
    assert any(f"(field {field})" in p and words in p for p in info.value.problems)


def test_a_word_yaml_reads_as_a_boolean_gets_a_hint_to_quote_it() -> None:
    with pytest.raises(ScenarioError, match="YAML reads 'on' as a boolean: quote it"):
        parse_scenario(GOOD.replace("id: s1", "id: on"))


def test_a_pack_without_fasteners_is_refused() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario("name: x\ncovers: [{id: top, center: [0, 0, 0.1]}]\nfasteners: []\n")
    assert info.value.field == "fasteners"


def test_heads_too_close_for_the_socket_and_stray_obstacles_are_named() -> None:
    text = GOOD + (
        "  - {id: s2, cover: top, size: M10, at: [0.019, 0.0]}\n"
        "obstacles:\n  - {id: f1, kind: foam, over: s1, offset: [0.2, 0.0]}\n"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="c.yaml")
    text_all = "\n".join(info.value.problems)
    assert "a socket over either would hit the other head" in text_all
    assert "touches nothing it is said to be over" in text_all


def test_a_number_where_a_name_is_meant_gets_a_hint() -> None:
    with pytest.raises(ScenarioError, match="as a number: quote it, '12'"):
        parse_scenario(GOOD.replace("id: s1", "id: 12"))


def test_a_nuts_default_torques_are_its_own_hand_tight_or_torqued() -> None:
    text = (
        "name: nuts\ncovers: [{id: top, center: [0.0, 0.0, 0.1]}]\nfasteners:\n"
        "  - {id: n1, kind: nut, size: M12, cover: top, at: [-0.05, 0.0]}\n"
        "  - {id: n2, kind: nut, size: M12, cover: top, at: [0.05, 0.0], tightening: torqued}\n"
        "  - {id: s1, size: M12, cover: top, at: [0.0, 0.05]}\n"
        "  - {id: s2, size: M12, cover: top, at: [0.0, -0.05], tightening: hand-tight}\n"
    )
    scenario = parse_scenario(text)
    loose, torqued, screw, hand_screw = (scenario.fastener(f) for f in ("n1", "n2", "s1", "s2"))
    assert (loose.breakaway(), loose.running()) == pytest.approx((0.15, 0.03))
    assert (torqued.breakaway(), torqued.running()) == pytest.approx((50.0, 4.0))
    assert (screw.breakaway(), screw.running()) == pytest.approx((50.0, 4.0))
    assert hand_screw.breakaway() == pytest.approx(0.15)


def test_a_fine_pitch_is_taken_and_a_pitch_no_iso_thread_has_is_refused() -> None:
    fine = parse_scenario(GOOD.replace("size: M10", "size: M10\n    pitch_mm: 1.25"))
    assert fine.fasteners[0].pitch_mm == 1.25
    refused = r"pitch 1.1 mm is no ISO 261 pitch of M10 \(coarse or common fine: 1.5, 1.25, 1 mm\)"
    with pytest.raises(ScenarioError, match=refused):
        parse_scenario(GOOD.replace("size: M10", "size: M10\n    pitch_mm: 1.1"))


def test_m4_to_m24_are_iso_sizes_with_their_own_default_torques() -> None:
    for size in ("M4", "M14", "M24"):
        spec = parse_scenario(GOOD.replace("size: M10", f"size: {size}")).fasteners[0]
        assert spec.nominal_breakaway() == DEFAULT_BREAKAWAY[size]


CENTRE = "center: [0.0, 0.0, 0.1]"
TWO = """\
name: two
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
  - id: wall
    center: [0.2, 0.0, 0.05]
    normal: "+x"
    size: [0.2, 0.08]
fasteners:
  - {id: s1, cover: top, at: [-0.025, 0.0]}
  - {id: s2, cover: top, at: [0.025, 0.0]}
  - {id: w1, cover: wall}
obstacles:
  - {id: cable1, kind: cable, over: [s1, s2], size: [0.2, 0.005, 0.0]}
"""


def test_a_tilted_cover_takes_any_upward_normal_and_refuses_one_facing_down() -> None:
    tilted = parse_scenario(GOOD.replace(CENTRE, f"{CENTRE}\n    normal: [0, -1, 2]"))
    normal = tilted.covers[0].normal
    assert not isinstance(normal, str) and sum(c * c for c in normal) == pytest.approx(1.0)
    assert tilted.covers[0].level() == pytest.approx(2 / 5**0.5)
    with pytest.raises(ScenarioError, match=r"faces down"):
        parse_scenario(GOOD.replace(CENTRE, f"{CENTRE}\n    normal: [0, 0.2, -1]"))


def test_one_obstacle_lies_over_several_heads_of_one_cover() -> None:
    scenario = parse_scenario(TWO)
    assert scenario.obstacles[0].heads == ("s1", "s2")
    with pytest.raises(ScenarioError, match=r"covers \['top', 'wall'\]: an obstacle lies on one"):
        parse_scenario(TWO.replace("over: [s1, s2]", "over: [s1, w1]"))
    short = TWO.replace("at: [0.025, 0.0]", "at: [0.1, 0.0]").replace("[0.2, 0.005", "[0.05, 0.005")
    with pytest.raises(ScenarioError, match=r"cable1 lies 62 mm from s2: it touches nothing .* 25 mm"):
        parse_scenario(short)
    with pytest.raises(ScenarioError, match=r"within 30° of level"):
        parse_scenario(TWO.replace("over: [s1, s2]", "over: [w1]"))
