"""The trace viewer page: one self-contained HTML file (timeline, state, plans, plots, pack map)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from importlib import resources

from planner.trace import Trace

PLACEHOLDER = "__TRACE_JSON__"


def viewer_template() -> str:
    """Return the viewer page with no trace embedded (it then loads ``?trace=URL``)."""
    return resources.files("api").joinpath("static/viewer.html").read_text(encoding="utf-8")


def render_trace_page(
    trace: Trace, image_url: str = "{step}/{name}.png", live: Mapping[str, str] | None = None
) -> str:
    """Return the viewer page with ``trace`` embedded, safe inside a script element.

    ``image_url`` says where a step's camera frames are: ``{step}`` and ``{name}`` are filled in.
    ``live`` (a served run: its ``events`` stream and ``trace`` URLs) lets the page follow a run
    that is still running; a finished run and a trace file render the same page without it.
    """
    data = trace.model_dump(mode="json")
    data["image_url"] = image_url
    if live is not None:
        data["live"] = dict(live)
    text = json.dumps(data).replace("</", "<\\/")
    return viewer_template().replace(PLACEHOLDER, text, 1)
