"""Build the longitudinal report of a patient (JSON-ready), and its printable HTML rendering."""

from __future__ import annotations

import html
import json
import uuid
from datetime import UTC, datetime
from typing import Any

import plotly.io as pio
from sqlalchemy.orm import Session

from gaitlab import __version__
from gaitlab.auth.service import CurrentUser
from gaitlab.patients.schemas import PatientOut
from gaitlab.patients.service import get_patient
from gaitlab.reports.charts import figure_json, trend_figure
from gaitlab.reports.schemas import ReportOut
from gaitlab.reports.tables import report_tables
from gaitlab.trends.labels import test_label
from gaitlab.trends.service import patient_trends
from gaitlab.visits.schemas import VisitOut
from gaitlab.visits.service import list_visits

REPORT_METRICS = (
    "step_length_m",
    "gait_speed_mps",
    "cadence_spm",
    "stride_length_m",
    "double_support_pct",
    "step_length_left_m",
    "step_length_right_m",
    "step_length_asymmetry_pct",
)
CHART_METRICS = REPORT_METRICS[:5]
"""Charted metrics; the left/right values and the asymmetry are in the tables."""


def build_report(session: Session, user: CurrentUser, patient_id: uuid.UUID) -> ReportOut:
    """The JSON report; serve it with ``exclude_unset`` (a row's ``unreliable``/``real_change`` only where its
    table has it)."""
    patient = get_patient(session, user, patient_id)
    trends = patient_trends(session, user, patient.id, REPORT_METRICS)
    by_visit = trends.visit_index()
    visits = list_visits(session, user, patient.id)
    doc = {
        "generated_at": datetime.now(UTC).isoformat(),
        "generator": f"GaitLab {__version__}",
        "patient": PatientOut.model_validate(patient).model_dump(mode="json"),
        "visits": [VisitOut.model_validate(v).model_dump(mode="json") for v in reversed(visits)],
        "trends": trends.model_dump(mode="json"),
        "tables": report_tables(trends),
        "figures": {
            m.metric: json.loads(pio.to_json(figure_json(trend_figure(m, by_visit))))
            for m in trends.metrics
            if m.metric in CHART_METRICS
        },
    }
    return ReportOut.model_validate(doc)


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2rem;color:#222}
h1{margin-bottom:.2rem} .meta{color:#555;margin-top:0}
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem} td,th{border:1px solid #ccc;padding:.25rem .5rem}
tr.unreliable td{color:#777;font-style:italic} tr.real td{font-weight:600}
.chart{page-break-inside:avoid;margin:1rem 0}
@media print{body{margin:1cm} .noprint{display:none}}
"""


def _table(table: dict[str, Any], caption: str) -> str:
    """A table of :func:`report_tables` as HTML (every cell escaped), ``caption`` its accessible name."""
    e = html.escape
    head = "".join(f'<th scope="col">{e(c)}</th>' for c in table["columns"])
    body = []
    for row in table["rows"]:
        cls = "unreliable" if row.get("unreliable") else ("real" if row.get("real_change") else "")
        cells = "".join(f"<td>{e(str(c))}</td>" for c in row["cells"])
        body.append(f'<tr class="{cls}">{cells}</tr>' if cls else f"<tr>{cells}</tr>")
    # named for screen readers only: the heading above it says the same to the eye
    return f'<table aria-label="{e(caption)}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def render_html(session: Session, user: CurrentUser, patient_id: uuid.UUID, plotly_js: str = "inline") -> str:
    """The printable report: patient, visits, one Plotly chart per metric (print to PDF from the browser)."""
    patient = get_patient(session, user, patient_id)
    trends = patient_trends(session, user, patient.id, REPORT_METRICS)
    by_visit = trends.visit_index()
    visits = list(reversed(list_visits(session, user, patient.id)))
    e = html.escape
    rows = "".join(
        f"<tr><td>{v.visit_at:%Y-%m-%d %H:%M}</td><td>{e(test_label(v.test))}</td><td>{e(v.condition or '')}</td>"
        f"<td>{e(v.notes or '')}</td></tr>"
        for v in visits
    )
    tables = report_tables(trends)
    charts = []
    for i, trend in enumerate(m for m in trends.metrics if m.metric in CHART_METRICS):
        include: bool | str = False
        if i == 0:
            include = True if plotly_js == "inline" else "cdn"
        fig_html = trend_figure(trend, by_visit).to_html(
            full_html=False, include_plotlyjs=include, config={"displaylogo": False}
        )
        charts.append(f'<section class="chart">{fig_html}</section>')
    born = f", born {patient.birth_date:%Y-%m-%d}" if patient.birth_date else ""
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Gait report — {e(patient.name)} — MRN {e(patient.mrn)} — {datetime.now(UTC):%Y-%m-%d}</title>
<style>{_CSS}</style></head>
<body>
<h1>Gait report — {e(patient.name)}</h1>
<p class="meta">MRN {e(patient.mrn)}{born} · {e(patient.diagnosis or "")} · generated
{datetime.now(UTC):%Y-%m-%d %H:%M} UTC by GaitLab {__version__}</p>
<p class="noprint">Print this page (Ctrl-P) to save it as PDF.</p>
<h2>Visits</h2>
<table><thead><tr><th>date</th><th>test</th><th>condition</th><th>notes</th></tr></thead><tbody>{rows}</tbody></table>
<h2>Results per visit</h2>
{_table(tables["visits"], "Results per visit")}
<h2>Changes between visits of the same condition</h2>
{_table(tables["changes"], "Changes") if tables["changes"]["rows"] else "<p>No two comparable visits yet.</p>"}
<ul>{"".join(f"<li>{e(n)}</li>" for n in tables["notes"])}</ul>
<h2>Freezing of gait</h2>
{_table(tables["freezing"], "Freezing of gait per visit") if tables["freezing"]["rows"] else "<p>No visit was analysed with the freezing-of-gait detector.</p>"}
<p>{e(" ".join(tables["freezing_notes"]))}</p>
<h2>Data quality</h2>
{_table(tables["quality"], "Data-quality notes") if tables["quality"]["rows"] else "<p>No data-quality notes.</p>"}
<h2>Trends</h2>
<p>One line per condition and test; ★ marks a real change from the previous visit of the same condition: it
reaches the published minimal clinically important difference for Parkinson's disease (step length 3.6 cm; gait
speed 0.06 m/s small, 0.14 m/s moderate) and exceeds the margin of the change (the visits' standard errors and
the simulator error; the real-walking error is assumed to cancel between visits analysed alike, see the notes
above). Error bars: the 95 % margin of each visit's value, real-walking error included. Hollow grey markers:
unreliable visits (too few steps).</p>
{"".join(charts)}
</body></html>"""
