"""The trace viewer page: one template for trace files and served runs (timeline, state, plans, plots, map).

Plots are drawn by Plotly from the ``plotly`` package's own bundle (``plotly.min.js``), never a CDN:
a trace file's page finds it beside itself (:func:`copy_plotly_beside` puts it there), a served
page at ``/static/plotly.min.js``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from planner.trace import Trace

PLACEHOLDER = "__TRACE_JSON__"
PLOTLY_PLACEHOLDER = "__PLOTLY_SRC__"
PLOTLY_FILE = "plotly.min.js"


def plotly_bundle() -> Path:
    """Return the path of the Plotly bundle shipped inside the ``plotly`` package."""
    return Path(str(resources.files("plotly") / "package_data" / PLOTLY_FILE))


def copy_plotly_beside(page: Path) -> Path:
    """Put the Plotly bundle beside a page written to disk (once per folder); return its path."""
    target = page.with_name(PLOTLY_FILE)
    bundle = plotly_bundle()
    if not target.exists() or target.stat().st_size != bundle.stat().st_size:
        shutil.copyfile(bundle, target)
    return target


def viewer_template(plotly_src: str = PLOTLY_FILE) -> str:
    """Return the viewer page with no trace embedded (it then loads ``?trace=URL``)."""
    page = resources.files("api").joinpath("static/viewer.html").read_text(encoding="utf-8")
    return page.replace(PLOTLY_PLACEHOLDER, plotly_src, 1)


def render_trace_page(
    trace: Trace,
    image_url: str = "{step}/{name}.png",
    live: Mapping[str, str] | None = None,
    plotly_src: str = PLOTLY_FILE,
) -> str:
    """Return the viewer page with ``trace`` embedded, safe inside a script element.

    ``image_url`` says where a step's camera frames are: ``{step}`` and ``{name}`` are filled in.
    ``live`` (a served run: its ``events`` stream and ``trace`` URLs) lets the page follow a run
    that is still running; a finished run and a trace file render the same page without it.
    ``plotly_src`` is where the page loads Plotly from.
    """
    data = trace.model_dump(mode="json")
    data["image_url"] = image_url
    if live is not None:
        data["live"] = dict(live)
    text = json.dumps(data).replace("</", "<\\/")
    return viewer_template(plotly_src).replace(PLACEHOLDER, text, 1)
