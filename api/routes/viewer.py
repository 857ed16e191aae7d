"""The trace viewer page of a run: the same page as a trace file's, following the run while it runs."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import FileResponse, HTMLResponse, RedirectResponse

from api.deps import ReadKeyDep, StoreDep
from api.routes.runs import load_run
from api.routes.traces import assemble_trace
from api.trace_page import plotly_bundle, render_trace_page

router = APIRouter(tags=["viewer"])
PLOTLY_URL = "/static/plotly.min.js"


@router.get(
    "/viewer/{run_id}", response_class=HTMLResponse, dependencies=[ReadKeyDep], include_in_schema=False
)
def viewer(run_id: str, store: StoreDep) -> HTMLResponse:
    """Return the viewer page of one run: its trace so far, images from its telemetry."""
    run = load_run(store, run_id)
    trace = assemble_trace(run, store.steps(run_id))
    base = f"/v1/runs/{run_id}"
    live = {"events": f"{base}/events", "trace": f"{base}/trace"}
    images = f"{base}/telemetry/{{step}}/{{name}}"
    page = render_trace_page(trace, image_url=images, live=live, plotly_src=PLOTLY_URL)
    return HTMLResponse(page)


@router.get(PLOTLY_URL, include_in_schema=False)
def plotly_js() -> FileResponse:
    """Return the Plotly bundle the viewer draws its plots with (shipped in the ``plotly`` package)."""
    cache = {"Cache-Control": "max-age=86400"}
    return FileResponse(plotly_bundle(), media_type="text/javascript", headers=cache)


@router.get("/", include_in_schema=False)
def root() -> RedirectResponse:
    """Send visitors to the API documentation."""
    return RedirectResponse("/docs")
