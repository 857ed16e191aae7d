"""``/docs`` renders the API's operations with no network (Playwright, /usr/bin/chromium)."""

from __future__ import annotations

import pytest
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"


@pytest.mark.browser
def test_api_documentation_renders_offline(served: str) -> None:
    page_path, operation = "/docs", ".opblock"
    foreign: list[str] = []
    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox"])
        page = browser.new_page()
        # anything outside the server is refused, as on a cell with no internet
        page.route("**/*", lambda r: r.continue_() if r.request.url.startswith(served) else (
            foreign.append(r.request.url), r.abort())[1])
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(f"{served}{page_path}")
        page.wait_for_selector(operation, timeout=30_000)
        assert page.locator(operation).count() >= 5
        assert "/v1/plans" in page.content()
        browser.close()
    assert foreign == [] and errors == []
