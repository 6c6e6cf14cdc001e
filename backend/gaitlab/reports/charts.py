"""Plotly figures of the report — the same figure specs the page renders (``figure.to_plotly_json()``)."""

from __future__ import annotations

import uuid
from typing import Any

import plotly.graph_objects as go

from gaitlab.trends.schemas import MetricTrend, TrendVisit

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


def trend_figure(trend: MetricTrend, visits: dict[uuid.UUID, TrendVisit]) -> go.Figure:
    """One line per configuration; points whose change reaches the MCID drawn as stars.

    ``visits``: :meth:`TrendsOut.visit_index` of the trends the metric comes from (dates and conditions).
    """
    fig = go.Figure()
    for i, series in enumerate(trend.series):
        color = PALETTE[i % len(PALETTE)]
        xs = [visits[p.visit_id].visit_at for p in series.points]
        ys = [p.value for p in series.points]
        hover = [
            f"{visits[p.visit_id].visit_at:%Y-%m-%d}<br>{visits[p.visit_id].condition or ''}<br>{trend.label}: "
            f"{'' if p.value is None else f'{p.value:.3g}'} {trend.unit}"
            + (
                ""
                if p.change is None
                else f"<br>change {p.change:+.3g}{' (' + p.mcid_level + ')' if p.mcid_level else ''}"
            )
            for p in series.points
        ]
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=ys,
                mode="lines+markers",
                name=series.key,
                line={"color": color},
                marker={
                    "color": color,
                    "size": [13 if p.mcid_level else 7 for p in series.points],
                    "symbol": ["star" if p.mcid_level else "circle" for p in series.points],
                },
                hovertext=hover,
                hoverinfo="text",
            )
        )
    mcid = ", ".join(f"{m.label} {m.value:g} {trend.unit}" for m in trend.mcid)
    fig.update_layout(
        title={"text": trend.label + (f" — MCID {mcid} (★ reached)" if mcid else "")},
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
