import type { PlotData } from "plotly.js-dist-min";
import { useMemo, useState } from "react";
import { apiPath } from "@/api/paths";
import { ScatterChart, trendTraces } from "@/components/charts";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDate, formatDateTime, isoDateTime } from "@/lib/format";
import { analysisIndex, visitDates, type MetricTrend, type TrendAnalysis } from "@/lib/trends";
import { testLabel } from "@/lib/visit-tests";
import { useReport, type Report, type ReportTable } from "../api/report";
import { plainFreezing, plainSentence, visitsSummed, type PlainContext } from "../plain-language";

function ReportChart({
  trend,
  visitAt,
  analyses,
}: {
  trend: MetricTrend;
  visitAt: ReadonlyMap<string, string>;
  analyses: ReadonlyMap<string, TrendAnalysis>;
}) {
  const data = useMemo<PlotData[]>(() => trendTraces(trend, visitAt, analyses), [trend, visitAt, analyses]);
  return (
    <ScatterChart
      name={`report-${trend.metric}`}
      label={`${trend.label} per visit`}
      description="One line per condition and test, ± the 95 % margin of each visit's value; ★ marks a real change from the previous visit of the same condition (it reaches the minimal clinically important difference and exceeds the margin of the change, in which the real-walking error is assumed to cancel); hollow grey markers: too few steps for a reliable mean."
      data={data}
      xTitle="visit date (date)"
      yTitle={`${trend.label.toLowerCase()} (${trend.unit})`}
      xType="date"
      height={260}
    />
  );
}

function useContext(report: Report): PlainContext {
  const visitAt = useMemo(() => visitDates(report.trends), [report.trends]);
  const analyses = useMemo(() => analysisIndex(report.trends), [report.trends]);
  return { visitAt, analyses };
}

function PatientVersion({ report }: { report: Report }) {
  const context = useContext(report);
  const sentences = report.trends.metrics
    .map((m) => plainSentence(m, context))
    .filter((s): s is string => s !== undefined);
  const step = report.trends.metrics.find((m) => m.metric === "step_length_m");
  const freezing = plainFreezing(report.trends.analyses, context.visitAt);
  const caveats = report.trends.analyses.some((a) => a.warnings.length > 0 || a.sides_swapped === true);
  return (
    <article className="report report--patient" aria-labelledby="report-patient-title">
      <h2 id="report-patient-title">Your walking, visit by visit</h2>
      <p>
        At each visit small sensors on your legs measured how you walk. {visitsSummed(report)} Visits are only
        compared with visits in the same condition (for example with or without your medication).
      </p>
      {sentences.length === 0 ? (
        <p>No measurement has been analysed yet.</p>
      ) : (
        <ul className="plain-list" data-testid="plain-sentences">
          {sentences.map((s) => (
            <li key={s}>{s}</li>
          ))}
        </ul>
      )}
      {freezing && <p data-testid="plain-freezing">{freezing}</p>}
      {caveats && (
        <p data-testid="plain-caveat">
          Some of the measurements had technical problems (listed in the clinician version); your care team takes
          them into account.
        </p>
      )}
      {step && step.series.length > 0 && (
        <ReportChart trend={step} visitAt={context.visitAt} analyses={context.analyses} />
      )}
      <p className="muted">Talk to your care team about what these results mean for you.</p>
    </article>
  );
}

/** A table built by the back end (the server-rendered report shows the same one); its caption is for screen
 * readers only — the heading above it says the same. */
function Table({ table, caption, name }: { table: ReportTable; caption: string; name: string }) {
  return (
    <div className="table-wrap">
      <table className="table table--compact" data-testid={name}>
        <caption className="visually-hidden">{caption}</caption>
        <thead>
          <tr>
            {table.columns.map((c) => (
              <th scope="col" key={c}>
                {c}
              </th>
            ))}
          </tr>
        </thead>
        <tbody>
          {table.rows.map((row, i) => (
            <tr
              key={`${row.analysis_id}-${String(i)}`}
              className={row.unreliable ? "row--unreliable" : row.real_change ? "row--real" : undefined}
            >
              {row.cells.map((cell, j) => (
                <td key={table.columns[j] ?? j}>{cell}</td>
              ))}
            </tr>
          ))}
        </tbody>
      </table>
    </div>
  );
}

function ClinicianVersion({ report }: { report: Report }) {
  const context = useContext(report);
  const { tables } = report;
  const charted = report.trends.metrics.filter((m) => m.metric in report.figures);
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
                <td>{isoDateTime(v.visit_at)}</td>
                <td>{testLabel(v.test)}</td>
                <td>{v.condition ?? ""}</td>
                <td>{v.notes ?? ""}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
      <h3>Results per visit</h3>
      <Table table={tables.visits} caption="Results per visit" name="report-results" />
      <h3>Changes between visits of the same condition</h3>
      {tables.changes.rows.length > 0 ? (
        <Table table={tables.changes} caption="Changes" name="report-changes" />
      ) : (
        <p className="muted">No two comparable visits yet.</p>
      )}
      <ul className="muted">
        {tables.notes.map((n) => (
          <li key={n}>{n}</li>
        ))}
      </ul>
      <h3>Freezing of gait</h3>
      {tables.freezing.rows.length > 0 ? (
        <Table table={tables.freezing} caption="Freezing of gait per visit" name="report-freezing" />
      ) : (
        <p className="muted">No visit was analysed with the freezing-of-gait detector.</p>
      )}
      {tables.freezing_notes.map((n) => (
        <p key={n} className="muted">
          {n}
        </p>
      ))}
      <h3>Data quality</h3>
      {tables.quality.rows.length > 0 ? (
        <Table table={tables.quality} caption="Data-quality notes" name="report-quality" />
      ) : (
        <p className="muted">No data-quality notes.</p>
      )}
      {charted.map((trend) => (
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
            <ReportChart trend={trend} visitAt={context.visitAt} analyses={context.analyses} />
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
          href={apiPath("/api/v1/patients/{patient_id}/report.html", { path: { patient_id: patientId } })}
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
