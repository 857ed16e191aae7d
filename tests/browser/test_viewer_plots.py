"""The viewer's plots, in a real browser (Playwright, /usr/bin/chromium): Plotly from the bundle
beside the trace file, axes with units, the tool limits drawn, nothing fetched from the network."""

from __future__ import annotations

from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from api.run_program import replan_loop, run_scenario
from api.telemetry_files import TelemetryFiles, telemetry_dir
from api.trace_summary import write_trace
from domain.errors import ProtectiveStopError
from domain.geometry import Pose
from domain.protective_stop import ProtectiveLimits, ProtectiveStop
from planner.replan_loop import LoopConfig
from planner.trace import TelemetryRef, Trace
from primitives.primitive import record_stop
from primitives.recorder import Recorder
from sim.doubles.scripted_cell import ScriptedCell, ScriptedRates
from sim.scenario import load_scenario
from sim.world import build_backend

CHROMIUM = "/usr/bin/chromium"


@pytest.fixture(scope="module")
def trace_page(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, int]:
    """A simulated m10_single run written as a trace file: its page, its insert and unfasten steps."""
    path = tmp_path_factory.mktemp("viewer") / "m10.json"
    scenario = load_scenario("m10_single")
    trace = run_scenario(scenario, grounding="geometric", observer=TelemetryFiles(telemetry_dir(path))).trace
    page = write_trace(trace, path)
    index = {s.action.split()[0].strip("("): s.index for s in trace.steps if s.action}
    return page, index["insert"], index["unfasten"]


@pytest.mark.browser
def test_a_locate_step_shows_its_frame_with_the_detection_boxed(trace_page) -> None:
    page_path, _, _ = trace_page
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(f"{page_path.as_uri()}#step=0")
        page.wait_for_selector("#plots svg.overlay rect")
        assert "the detected head (score" in page.locator("#plots").inner_text()
        width = float(page.locator("#plots svg.overlay rect").first.get_attribute("width") or 0)
        assert 5 < width < 200  # a head-sized box on the 420 px frame
        assert page.locator("#plots svg.overlay polygon.hex").count() >= 1  # and the fitted hexagon
        browser.close()


@pytest.mark.browser
def test_force_and_torque_angle_plots_render_with_axes_and_limits(trace_page, artifacts: Path) -> None:
    page_path, insert, unfasten = trace_page
    assert (page_path.parent / "plotly.min.js").exists()
    foreign: list[str] = []
    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        page.route("**/*", lambda r: r.continue_() if r.request.url.startswith("file://") else (
            foreign.append(r.request.url), r.abort())[1])
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.goto(f"{page_path.as_uri()}#step={insert}")
        page.wait_for_selector("#plots .js-plotly-plot")
        text = page.locator("#plots").inner_text()
        assert "time since the skill started (s)" in text and "force (N)" in text
        assert "limit 80 N" in text
        assert "decided (clamped s1)" in text and "by contact-" in text  # the probe's decision, marked
        why = page.locator("#why").inner_text()
        assert "through (unfasten s1) → (deposit s1)" in why and "why this fastener now" in why
        assert "its preconditions were achieved by" in why and "(aimed s1) (step" in why
        page.locator("#why a[data-step]").first.click()  # a causal link opens the step that made the fact
        assert page.locator("#step-title").inner_text().startswith("Step 1: (mate nut-runner s1)")
        page.goto(f"{page_path.as_uri()}#step={insert}")
        page.reload()
        page.wait_for_selector("#plots .js-plotly-plot")
        page.screenshot(path=str(artifacts / "insert.png"), full_page=True)
        page.goto(f"{page_path.as_uri()}#step={unfasten}")
        page.reload()
        page.wait_for_selector("#plots .js-plotly-plot")
        text = page.locator("#plots").inner_text()
        assert "spindle angle (turns)" in text and "tool limit 60 N·m" in text
        assert "travel (mm)" in text
        assert page.locator("#beliefs .js-plotly-plot").count() == 1
        assert page.locator("#latency .js-plotly-plot").count() == 1
        browser.close()
    assert foreign == [] and errors == []


@pytest.mark.browser
def test_pack_map_has_its_cover_and_scale_and_a_hand_over_card_links_its_evidence(
    tmp_path: Path, artifacts: Path
) -> None:
    path = tmp_path / "seized.json"
    trace = run_scenario(load_scenario("m10_seized"), grounding="geometric").trace
    page_path = write_trace(trace, path)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(f"{page_path.as_uri()}#fastener=s1")
        page.wait_for_selector("#cards .card")
        drawn = page.locator("#map").inner_html()
        assert "10 cm" in drawn and page.locator("#planes .tab.on").count() == 1
        assert "true place (simulation)" in drawn  # the head's true place beside the estimate
        card = page.locator("#cards .card").first.inner_text()
        assert "s1" in card and "loosen it by hand" in card and "seized" in card
        page.screenshot(path=str(artifacts / "hand-over.png"), full_page=True)
        page.locator("#cards a[data-step]").first.click()
        assert "(unfasten s1)" in page.locator("#step-title").inner_text()
        shown = page.locator("#timeline .step").all_inner_texts()
        assert shown and all("s1" in t for t in shown[:-1])  # followed: s1's steps (and the last, done)
        browser.close()


@pytest.mark.browser
def test_a_replan_step_shows_its_cause_the_plan_diff_and_the_plan_stability(
    tmp_path: Path, artifacts: Path
) -> None:
    rates = ScriptedRates(partial_clamp=1.0, lost_contact=0, obstacle=0, seized=0, stripped=0, unsure_probe=0)
    cell = ScriptedCell.random_pack(2, seed=4, rates=rates)
    trace = replan_loop(cell, LoopConfig(scenario="replans")).run()
    replan = next(s for s in trace.steps if s.index > 0 and s.replan_cause)
    page_path = write_trace(trace, tmp_path / "replans.json")
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(f"{page_path.as_uri()}#step={replan.index}")
        page.wait_for_selector("#why .replan")
        why = page.locator("#why").inner_text()
        assert "Replanned because" in why and replan.replan_cause[:30] in why and "plan stability" in why
        assert page.locator("#plan li.added").count() + page.locator("#plan li.removed").count() >= 1
        page.screenshot(path=str(artifacts / "replan.png"), full_page=True)
        browser.close()


def _sleeve_stop() -> ProtectiveStop:
    """A real protective stop: the socket pressed on the cover past a 10 N sleeve limit (docs/safety.md)."""
    backend = build_backend(load_scenario("m10_single"))
    try:
        top = backend.world.scenario.cover("top").center[2]
        down = (0.0, 0.0, 0.0, 1.0)
        backend.move_tool(Pose((0.12, 0.08, top + 0.03), down), speed=0.25, force_limit=1e4)
        limits = ProtectiveLimits(force=80.0, sleeve=10.0, skill="insert", phase="touch")
        backend.set_protective_limits(limits)
        with pytest.raises(ProtectiveStopError) as caught:
            backend.move_tool(Pose((0.12, 0.08, top - 0.02), down), speed=0.03, force_limit=1e4)
        return caught.value.stop
    finally:
        backend.close()


@pytest.mark.browser
def test_a_protective_stop_step_plots_the_controllers_reading_with_the_limit(
    trace_page, artifacts: Path
) -> None:
    """The stop's telemetry as a skill records it, put into the insert step of a real trace."""
    page_path, insert, _ = trace_page
    stop = _sleeve_stop()
    recorder = Recorder()
    recorder.sample(limit_force=stop.limit, limit_torque=60.0)
    record_stop(recorder, ProtectiveStopError(stop))
    series = recorder.telemetry().series
    refs = [TelemetryRef(name=k, kind="series", values=list(v)) for k, v in series.items()]
    trace = Trace.model_validate_json((page_path.with_suffix(".json")).read_text())
    reason = f"insert stopped: {stop.describe()}"
    change = {"outcome": "limit-stop", "outcome_reason": reason, "telemetry": refs}
    steps = [s.model_copy(update=change) if s.index == insert else s for s in trace.steps]
    stopped = write_trace(trace.model_copy(update={"steps": steps}), page_path.with_name("stopped.json"))
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(f"{stopped.as_uri()}#step={insert}")
        page.wait_for_selector("#plots .chart.stop.js-plotly-plot")
        text = page.locator("#plots .chart.stop").inner_text()
        assert "time from the breach (ms)" in text and "limit 10 N" in text
        assert "breach · peak" in text and "stopped in" in text
        assert errors == []
        assert "stop_peak" in page.locator("#scalars").inner_text()
        page.screenshot(path=str(artifacts / "protective-stop.png"), full_page=True)
        browser.close()
