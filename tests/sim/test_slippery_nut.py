"""A hand-tight M10 nut on slippery flats (head friction 0.21, a drifted pack's): it comes off whole."""

import pytest

from api.run_program import run_scenario
from sim.scenario import parse_scenario

pytestmark = pytest.mark.slow  # one physics rollout (about half a minute)

SLIPPERY = """
name: nut_m10_slippery
seed: 0
tool:
  start: gripper
friction:
  heads: 0.21
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: n1
    kind: nut
    size: M10
    cover: top
    engaged_length_mm: 5.0
"""


def test_a_lift_of_fingers_sliding_on_the_flats_is_not_taken_for_a_free_nut():
    result = run_scenario(parse_scenario(SLIPPERY), grounding="geometric")
    trace = result.trace
    turned = next(s for s in trace.steps if s.action == "(unfasten n1)")
    strokes = int(turned.outcome_reason.split("free after ")[1].split()[0])
    assert strokes * 1.5 / 6 >= 0.5 * 5.0  # M10 coarse pitch 1.5 mm, a sixth of a turn a stroke
    assert trace.removed == 1 and result.world_truth().in_bin == ("n1",)


VERY_SLIPPERY = SLIPPERY.replace("name: nut_m10_slippery", "name: nut_m10_very_slippery").replace(
    "heads: 0.21", "heads: 0.08"
)


def test_fingers_that_slip_round_a_nut_let_go_and_the_deep_socket_takes_it_off():
    # at 0.08 the 15 N fingers give about a tenth of what the rated pads give: they slip both ways
    result = run_scenario(parse_scenario(VERY_SLIPPERY), grounding="geometric")
    steps = [(s.action, s.outcome, s.outcome_reason) for s in result.trace.steps if s.action]
    slipped = next(i for i, (action, _, _) in enumerate(steps) if action == "(unfasten n1)")
    assert steps[slipped][1] == "failed" and "slips in the 15 N fingers either way" in steps[slipped][2]
    after = [action for action, _, _ in steps[slipped + 1:]]
    socket = ["(release n1)", "(change-tool gripper deep-socket-runner)", "(mate deep-socket-runner n1)"]
    assert after[:3] == socket
    assert after[-2:] == ["(unfasten n1)", "(deposit n1)"]
    assert result.trace.removed == 1 and result.world_truth().in_bin == ("n1",)
    assert not any("seized" in (s.outcome_reason or "") for s in result.trace.steps)
