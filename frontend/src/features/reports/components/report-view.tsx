import type { PlotData } from "plotly.js-dist-min";
import { useMemo, useState } from "react";
import { ScatterChart, seriesColor } from "@/components/charts";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import type { Schemas } from "@/api/client";
import { fmt, formatDate, formatDateTime } from "@/lib/format";
import { useReport, type Report } from "../api/report";
import { reachesMcid, visitDates } from "@/features/patients/trends";
import { plainSentence } from "../plain-language";

type MetricTrend = Schemas["MetricTrend"];

function ReportChart({ trend, visitAt }: { trend: MetricTrend; visitAt: ReadonlyMap<string, string> }) {
  const data = useMemo<PlotData[]>(
    () =>
      trend.series.map((s, i) => ({
        mode: "lines+markers",
        name: s.key,
        x: s.points.map((p) => visitAt.get(p.visit_id) ?? null),
        y: s.points.map((p) => p.value),
        line: { color: seriesColor(i) },
        marker: {
          color: seriesColor(i),
          symbol: s.points.map((p) => (reachesMcid(p) ? "star" : "circle")),
          size: s.points.map((p) => (reachesMcid(p) ? 13 : 8)),
        },
      })),
    [trend, visitAt],
  );
  return (
    <ScatterChart
      name={`report-${trend.metric}`}
      label={`${trend.label} per visit`}
      description="One point per visit and configuration; ★ marks a change from the previous visit that reaches the minimal clinically important difference."
      data={data}
      xTitle="visit date (date)"
      yTitle={`${trend.label.toLowerCase()} (${trend.unit})`}
      xType="date"
      height={260}
    />
  );
}

function PatientVersion({ report }: { report: Report }) {
  const visitAt = useMemo(() => visitDates(report.trends), [report.trends]);
  const sentences = report.trends.metrics.map(plainSentence).filter((s): s is string => s !== undefined);
  const step = report.trends.metrics.find((m) => m.metric === "step_length_m");
  return (
    <article className="report report--patient" aria-labelledby="report-patient-title">
      <h2 id="report-patient-title">Your walking, visit by visit</h2>
      <p>
        At each visit small sensors on your legs measured how you walk. This page sums up what they found for{" "}
        {report.visits.length} visit{report.visits.length === 1 ? "" : "s"}.
      </p>
      {sentences.length === 0 ? (
        <p>No measurement has been analysed yet.</p>
      ) : (
        <ul className="plain-list">
          {sentences.map((s) => (
            <li key={s}>{s}</li>
          ))}
        </ul>
      )}
      {step && step.series.length > 0 && <ReportChart trend={step} visitAt={visitAt} />}
      <p className="muted">Talk to your care team about what these results mean for you.</p>
    </article>
  );
}

function ClinicianVersion({ report }: { report: Report }) {
  const visitAt = useMemo(() => visitDates(report.trends), [report.trends]);
  return (
    <article className="report report--clinician" aria-labelledby="report-clinician-title">
      <h2 id="report-clinician-title">Clinician report</h2>
      <h3>Visits</h3>
      <div className="table-wrap">
        <table className="table table--compact">
          <thead>
            <tr>
              <th scope="col">Date</th>
              <th scope="col">Test</th>
              <th scope="col">Condition</th>
              <th scope="col">Notes</th>
            </tr>
          </thead>
          <tbody>
            {report.visits.map((v) => (
              <tr key={v.id}>
                <td>{formatDateTime(v.visit_at)}</td>
                <td>{v.test}</td>
                <td>{v.condition ?? ""}</td>
                <td>{v.notes ?? ""}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
      {report.trends.metrics.map((trend) => (
        <section key={trend.metric} className="report__metric">
          <h3>
            {trend.label} ({trend.unit})
          </h3>
          {trend.mcid.length > 0 && (
            <p className="muted">
              MCID: {trend.mcid.map((m) => `${m.label} ${String(m.value)} ${trend.unit}`).join(", ")} —{" "}
              {trend.mcid[0]?.source}
            </p>
          )}
          {trend.series.length === 0 ? (
            <p className="muted">No values.</p>
          ) : (
            <>
              <ReportChart trend={trend} visitAt={visitAt} />
              <div className="table-wrap">
                <table className="table table--compact">
                  <thead>
                    <tr>
                      <th scope="col">Configuration</th>
                      <th scope="col">Visit</th>
                      <th scope="col">Value</th>
                      <th scope="col">Change</th>
                      <th scope="col">MCID reached</th>
                    </tr>
                  </thead>
                  <tbody>
                    {trend.series.flatMap((s) =>
                      s.points.map((p) => (
                        <tr key={`${s.key}-${p.visit_id}`}>
                          <td>{s.key}</td>
                          <td>{formatDate(visitAt.get(p.visit_id) ?? "")}</td>
                          <td>{fmt(p.value, 3)}</td>
                          <td>{p.change === null ? "–" : `${p.change >= 0 ? "+" : ""}${fmt(p.change, 3)}`}</td>
                          <td>{p.mcid_level ?? (trend.mcid.length ? "no" : "–")}</td>
                        </tr>
                      )),
                    )}
                  </tbody>
                </table>
              </div>
            </>
          )}
        </section>
      ))}
    </article>
  );
}

/** Printable longitudinal report: a plain-language version for the patient and a detailed one. */
export function ReportView({ patientId }: { patientId: string }) {
  const report = useReport(patientId);
  const [audience, setAudience] = useState<"patient" | "clinician">("patient");
  if (report.isPending) return <Spinner label="Preparing the report…" />;
  if (report.isError) return <ErrorMessage error={report.error} title="Could not build the report" />;
  const r = report.data;
  return (
    <div className="stack">
      <header className="page-head">
        <h1>Gait report — {r.patient.name}</h1>
        <p className="muted">
          MRN {r.patient.mrn}
          {r.patient.birth_date ? ` · born ${formatDate(r.patient.birth_date)}` : ""} · generated{" "}
          {formatDateTime(r.generated_at)} by {r.generator}
        </p>
      </header>
      <div className="toolbar no-print">
        <fieldset className="segmented">
          <legend className="visually-hidden">Version of the report</legend>
          <label className="choice">
            <input
              type="radio"
              name="audience"
              checked={audience === "patient"}
              onChange={() => setAudience("patient")}
            />
            For the patient
          </label>
          <label className="choice">
            <input
              type="radio"
              name="audience"
              checked={audience === "clinician"}
              onChange={() => setAudience("clinician")}
            />
            For the clinician
          </label>
        </fieldset>
        <button type="button" className="button button--primary" onClick={() => window.print()}>
          Print
        </button>
        <a
          className="button button--secondary"
          href={`/api/v1/patients/${patientId}/report.html`}
          target="_blank"
          rel="noreferrer"
        >
          Server-rendered HTML report
        </a>
      </div>
      {audience === "patient" ? <PatientVersion report={r} /> : <ClinicianVersion report={r} />}
    </div>
  );
}
