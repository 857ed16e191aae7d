"""The viewer of a served run, in a real browser (Playwright driving /usr/bin/chromium): it follows
the run live over server-sent events and asks nothing of any other origin."""

from __future__ import annotations

import time
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
PACK = """name: live-pack
seed: 3
covers:
  - {id: top, center: [0, 0, 0.1], size: [0.6, 0.2]}
fasteners:
""" + "".join(f"  - {{id: s{i + 1}, size: M8, cover: top, at: [{0.05 * i:.2f}, 0.0]}}\n" for i in range(6))


def steps_shown(page) -> int:  # type: ignore[no-untyped-def]
    return int(page.locator("#timeline .step").count())


@pytest.mark.browser
def test_a_running_run_appears_live_and_gains_steps(served: str, artifacts: Path) -> None:
    run_id = httpx.post(f"{served}/v1/runs", json={"scenario_text": PACK}).json()["id"]
    foreign: list[str] = []
    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("request", lambda r: None if r.url.startswith(served) else foreign.append(r.url))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("response", lambda r: errors.append(f"{r.status} {r.url}") if r.status >= 400 else None)
        page.goto(f"{served}/viewer/{run_id}")
        page.wait_for_selector("#timeline .step")
        first = steps_shown(page)
        deadline = time.monotonic() + 60
        while steps_shown(page) <= first + 2 and time.monotonic() < deadline:
            page.wait_for_timeout(200)
        later = steps_shown(page)
        assert later > first + 2, f"the page stayed at {first} → {later} steps"
        assert "live" in page.locator("#summary").inner_text()
        # the newest step is selected while the reader has not picked one
        title = page.locator("#step-title").inner_text()
        assert title.startswith(f"Step {later - 1}:") or title.startswith(f"Step {later}:"), title
        page.screenshot(path=str(artifacts / "live.png"))
        # a click picks a step: new steps no longer move the selection
        page.locator("#timeline .step").first.click()
        page.wait_for_timeout(800)
        assert page.locator("#step-title").inner_text().startswith("Step 0:")
        page.keyboard.press("ArrowRight")
        assert page.locator("#step-title").inner_text().startswith("Step 1:")
        browser.close()
    assert foreign == [] and errors == []
