"""Plotly figures of the report — the same figure specs the page renders (``figure.to_plotly_json()``)."""

from __future__ import annotations

import html
import uuid
from typing import Any

import plotly.graph_objects as go

from gaitlab.trends.schemas import MetricTrend, TrendPoint, TrendVisit

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def _hover(trend: MetricTrend, visit: TrendVisit, p: TrendPoint) -> str:
    value = "" if p.value is None else f"{p.value:.3g}"
    m95 = p.margin_95()
    margin = "" if m95 is None else f" ± {m95:.2g}"
    text = (
        # the condition is user text: shown, never read as Plotly's HTML subset
        f"{visit.visit_at:%Y-%m-%d}<br>{html.escape(visit.condition or '', quote=False)}<br>{trend.label}: {value}{margin} {trend.unit}"
    )
    if p.n is not None:
        text += f" (n = {p.n})"
    if not p.reliable:
        text += "<br>unreliable: too few steps"
    if p.change is not None:
        text += f"<br>change {p.change:+.2g}" + (" — a real change" if p.real_change else "")
    return text


def trend_figure(trend: MetricTrend, visits: dict[uuid.UUID, TrendVisit]) -> go.Figure:
    """One line per series (configuration, condition, test); ± the 95 % margin of each visit's value; a real
    change (MCID reached and beyond the margin) drawn as a star; unreliable visits as hollow grey markers off
    the line.

    ``visits``: :meth:`TrendsOut.visit_index` of the trends the metric comes from (dates and conditions).
    """
    fig = go.Figure()
    for i, series in enumerate(trend.series):
        color = PALETTE[i % len(PALETTE)]
        good = [p for p in series.points if p.reliable]
        weak = [p for p in series.points if not p.reliable and p.value is not None]
        for points, reliable in ((good, True), (weak, False)):
            if not points:
                continue
            errors = [p.margin_95() for p in points]
            fig.add_trace(
                go.Scatter(
                    x=[visits[p.visit_id].visit_at for p in points],
                    y=[p.value for p in points],
                    mode="lines+markers" if reliable else "markers",
                    name=html.escape(
                        series.label if reliable else f"{series.label} — unreliable (too few steps)",
                        quote=False,  # Plotly decodes &lt; &gt; &amp; but would show &quot; as it is
                    ),
                    line={"color": color},
                    marker={
                        "color": color if reliable else "#888888",
                        "size": [13 if p.real_change else 8 for p in points],
                        "symbol": [
                            "star" if p.real_change else ("circle" if reliable else "circle-open")
                            for p in points
                        ],
                    },
                    error_y={"type": "data", "array": errors, "visible": any(e is not None for e in errors)},
                    hovertext=[_hover(trend, visits[p.visit_id], p) for p in points],
                    hoverinfo="text",
                )
            )
    mcid = ", ".join(f"{m.label} {m.value:g} {trend.unit}" for m in trend.mcid)
    fig.update_layout(
        title={"text": trend.label + (f" — MCID {mcid} (★ a real change)" if mcid else "")},
        xaxis_title="visit",
        yaxis_title=f"{trend.label} ({trend.unit})",
        template="plotly_white",
        height=320,
        margin={"l": 60, "r": 20, "t": 50, "b": 40},
        legend={"orientation": "h", "y": -0.25},
    )
    return fig


def figure_json(fig: go.Figure) -> dict[str, Any]:
    """The figure as plain JSON (data + layout) for the page's Plotly."""
    spec: dict[str, Any] = fig.to_plotly_json()
    return {"data": spec.get("data", []), "layout": spec.get("layout", {})}
