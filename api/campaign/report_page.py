"""The report's static HTML page: plotly figures with the plotly.js bundle inline (works offline).

The first figure carries the bundle (``include_plotlyjs=True``), the others reuse it; no CDN.
"""

from __future__ import annotations

import html

import plotly.graph_objects as go
from plotly.subplots import make_subplots

from api.campaign.failure_causes import REPORTED_CLASSES
from api.campaign.summary import CampaignSummary, Headline

OUTCOME_COLOURS = {"removed": "#2e7d32", "handed over": "#f9a825", "pending": "#9e9e9e"}
STYLE = """
body { font-family: system-ui, sans-serif; margin: 2rem; color: #222; }
table { border-collapse: collapse; margin: 1rem 0; }
td, th { border: 1px solid #ccc; padding: 0.3rem 0.7rem; text-align: right; }
td:first-child { text-align: left; }
.false-removals { font-size: 2rem; font-weight: bold; padding: 0.8rem 1.2rem; display: inline-block; }
.ok { background: #e8f5e9; color: #1b5e20; } .bad { background: #b71c1c; color: white; }
"""


def render_page(summary: CampaignSummary, title: str = "campaign") -> str:
    """Return the whole page."""
    figures = [
        _outcomes_figure(summary),
        _cycle_figure(summary),
        _causes_figure(summary),
        _confusion_figure(summary),
        _retries_figure(summary),
    ]
    parts = [fig.to_html(full_html=False, include_plotlyjs=(k == 0)) for k, fig in enumerate(figures)]
    return (
        f"<!doctype html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{STYLE}</style></head><body>\n<h1>{html.escape(title)}</h1>\n"
        f"{_false_removal_banner(summary.headline)}\n{_headline_html(summary.headline)}\n"
        + "\n".join(f"<section>{part}</section>" for part in parts)
        + "\n</body></html>\n"
    )


def _false_removal_banner(h: Headline) -> str:
    css = "ok" if h.false_removals == 0 else "bad"
    return (
        f"<div class='false-removals {css}' id='false-removals'>false removals: {h.false_removals}</div>"
        "<p>Reported removed while the simulator says the fastener is not in the bin; must be 0.</p>"
    )


def _headline_html(h: Headline) -> str:
    rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>" for k, v in h.rows())
    return f"<table id='headline'>{rows}</table>"


def _outcomes_figure(summary: CampaignSummary) -> go.Figure:
    fig = make_subplots(
        rows=1, cols=len(summary.breakdowns), subplot_titles=[f"per {b.by}" for b in summary.breakdowns]
    )
    for col, b in enumerate(summary.breakdowns, start=1):
        values = [row[0] for row in b.rows]
        for index, (name, colour) in enumerate(OUTCOME_COLOURS.items(), start=2):
            fig.add_trace(
                go.Bar(
                    x=values,
                    y=[row[index] for row in b.rows],
                    name=name,
                    marker_color=colour,
                    legendgroup=name,
                    showlegend=col == 1,
                ),
                row=1,
                col=col,
            )
    fig.update_layout(barmode="stack", title="Success per fastener size, kind and true fault", height=420)
    return fig


def _cycle_figure(summary: CampaignSummary) -> go.Figure:
    fig = go.Figure()
    for outcome in ("removed", "handed-over", "pending"):
        values = [f.cycle_seconds for f in summary.facts if f.outcome == outcome]
        if values:
            fig.add_trace(go.Histogram(x=values, name=outcome, opacity=0.75, nbinsx=30))
    fig.update_layout(
        barmode="overlay",
        title="Cycle time per fastener (simulated seconds)",
        xaxis_title="s",
        yaxis_title="fasteners",
        height=380,
    )
    return fig


def _causes_figure(summary: CampaignSummary) -> go.Figure:
    labels = [f"{phase}: {cause}" for phase, cause, _ in summary.causes]
    counts = [n for _, _, n in summary.causes]
    fig = go.Figure(go.Bar(x=counts, y=labels, orientation="h", marker_color="#f9a825"))
    fig.update_layout(
        title="Failure causes of hand-overs (explore / grasp / unfasten, as Table 2 of the tactile paper)",
        xaxis_title="hand-overs",
        height=max(300, 40 * len(labels) + 120),
        yaxis={"autorange": "reversed"},
    )
    return fig


def _confusion_figure(summary: CampaignSummary) -> go.Figure:
    faults = sorted({t for t, _ in summary.confusion})
    reported = [c for c in REPORTED_CLASSES if any(r == c for _, r in summary.confusion)]
    z = [[summary.confusion.get((t, r), 0) for r in reported] for t in faults]
    fig = go.Figure(go.Heatmap(z=z, x=reported, y=faults, colorscale="Blues", text=z, texttemplate="%{text}"))
    fig.update_layout(
        title="Hand-over correctness: true fault × reported outcome",
        xaxis_title="reported",
        yaxis_title="true fault",
        height=380,
    )
    return fig


def _retries_figure(summary: CampaignSummary) -> go.Figure:
    fig = make_subplots(rows=1, cols=2, subplot_titles=["replans per fastener", "re-inserts per fastener"])
    fig.add_trace(go.Histogram(x=[f.replans for f in summary.facts], name="replans"), row=1, col=1)
    fig.add_trace(go.Histogram(x=[f.reinserts for f in summary.facts], name="re-inserts"), row=1, col=2)
    fig.update_xaxes(dtick=1)  # whole counts
    fig.update_layout(title="Replans and re-inserts per fastener", showlegend=False, height=360)
    return fig
