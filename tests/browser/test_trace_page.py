"""The trace viewer page, rendered by a real headless Chromium."""

import re

import pytest

from api.run_program import replan_loop
from api.trace_summary import write_trace
from domain.observation import Fault
from planner.replan_loop import LoopConfig
from sim.doubles.scripted_cell import ScriptedCell, ScriptedRates


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    cell = ScriptedCell.random_pack(6, seed=5, faults={"s2": Fault.SEIZED})
    trace = replan_loop(cell, LoopConfig(scenario="browser-6", seed=5)).run()
    return write_trace(trace, tmp_path_factory.mktemp("trace") / "run.json"), trace


@pytest.mark.browser
def test_viewer_renders_timeline_map_and_fastener_outcomes(page, dump_dom):
    path, trace = page
    dom = dump_dom(path.as_uri())
    assert "unfasten · browser-6 · seed 5" in dom
    assert len(re.findall(r'<div class="step[^"]*" data-i="\d+"', dom)) == len(trace.steps)
    assert "(locate s1)" in dom and "Why:" in dom
    assert 'class="handed-over"' in dom and "seized" in dom
    assert dom.count("<circle") >= 2 * len(trace.fasteners)


@pytest.mark.browser
def test_viewer_screenshot_is_a_picture(page, screenshot):
    path, _ = page
    png = screenshot(path.as_uri())
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


@pytest.mark.browser
def test_viewer_shows_which_grounding_decided_and_its_abstentions(tmp_path, dump_dom):
    cell = ScriptedCell.random_pack(1, seed=3, rates=ScriptedRates(unsure_probe=1.0, obstacle=0.0))
    trace = replan_loop(cell, LoopConfig(scenario="browser-abstain", seed=3)).run()
    abstained = next(
        s.index for s in trace.steps if any(b.source and not b.known for b in s.state)
    )  # an unsure probe leaves the contact state unknown: the rule abstained
    path = write_trace(trace, tmp_path / "abstain.json")
    dom = dump_dom(f"{path.as_uri()}#step={abstained}")
    assert "grounded by" in dom and "contact-net v" in dom  # the neural groundings are the default
    assert ">abstained<" in dom
    assert re.search(r"success \d\.\d\d · part \d\.\d\d · lost \d\.\d\d", dom)  # what the model said


@pytest.mark.browser
def test_viewer_shows_each_disagreement_and_how_it_was_resolved(page, tmp_path, dump_dom):
    from planner.trace import FactBelief

    _, trace = page
    said = "image says clear at 0.99 (target-clear v2), touch says obstructed at 0.99 (touch v1)"
    held = FactBelief(fact="(target-clear s1)", value=False, confidence=0.5, known=False,
                      source="target-clear v2 + touch v1", disagreement=said)
    known = FactBelief(
        fact="(target-clear s1)", value=True, confidence=0.99, known=True, source="target-clear v2"
    )

    def with_belief(step, belief):
        others = [b for b in step.state if b.fact != belief.fact]
        return step.model_copy(update={"state": [*others, belief]})

    steps = list(trace.steps)
    steps[2], steps[3] = with_belief(steps[2], held), with_belief(steps[3], held)
    steps[4] = with_belief(steps[4], known)
    edited = trace.model_copy(update={"steps": steps, "disagreements": 1})
    path = write_trace(edited, tmp_path / "disagree.json")
    dom = dump_dom(f"{path.as_uri()}#step=5")
    assert "Where two senses disagreed" in dom and said in dom
    assert f"step 4, after {steps[3].action}: true · 0.99 by target-clear v2" in dom
    assert "1 disagreements" in dom
    early = dump_dom(f"{path.as_uri()}#step=2")
    assert ">disagreement<" in early and "not yet: held unknown" in early
