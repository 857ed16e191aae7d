"""A minimal trace viewer page (the full viewer is later work): the step timeline and live events."""

from __future__ import annotations

import json

from fastapi import APIRouter
from fastapi.responses import HTMLResponse, RedirectResponse

from api.deps import StoreDep
from api.routes.runs import load_run

router = APIRouter(tags=["viewer"])

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>unfasten run {run_id}</title>
<style>body{{font:14px system-ui;margin:2em}}table{{border-collapse:collapse}}
td,th{{padding:2px 8px;border-bottom:1px solid #ddd;text-align:left}}
.failed,.fault{{color:#b00}}.succeeded{{color:#070}}</style></head>
<body><h1>Run <code>{run_id}</code></h1><p id="status">loading…</p>
<table><thead><tr><th>#</th><th>action</th><th>outcome</th><th>why</th><th>replan cause</th></tr></thead>
<tbody id="steps"></tbody></table>
<script>
const id = {run_id_json};
const row = s => `<tr><td>${{s.index}}</td><td>${{s.action ?? "—"}}</td>`
  + `<td class="${{s.outcome}}">${{s.outcome}}</td>`
  + `<td>${{(s.why && s.why.summary) || ""}}</td><td>${{s.replan_cause || ""}}</td></tr>`;
async function refresh() {{
  const trace = await (await fetch(`/v1/runs/${{id}}/trace`)).json();
  document.getElementById("status").textContent =
    `${{trace.scenario}} seed ${{trace.seed}}: ${{trace.status}}, ${{trace.steps.length}} steps, `
    + `${{trace.removed}} removed, ${{trace.handed_over}} handed over ${{trace.message || ""}}`;
  document.getElementById("steps").innerHTML = trace.steps.map(row).join("");
}}
const events = new EventSource(`/v1/runs/${{id}}/events`);
events.addEventListener("step-finished", refresh);
events.addEventListener("run-finished", () => {{ events.close(); refresh(); }});
refresh();
</script></body></html>"""


@router.get("/viewer/{run_id}", response_class=HTMLResponse, include_in_schema=False)
def viewer(run_id: str, store: StoreDep) -> HTMLResponse:
    """Return the viewer page of one run."""
    run = load_run(store, run_id)
    return HTMLResponse(PAGE.format(run_id=run.id, run_id_json=json.dumps(run.id)))


@router.get("/", include_in_schema=False)
def root() -> RedirectResponse:
    """Send visitors to the API documentation."""
    return RedirectResponse("/docs")
