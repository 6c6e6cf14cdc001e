import { useEffect, useMemo } from "react";
import { Link } from "react-router";
import { apiPath } from "@/api/paths";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { usePatient, useVisit } from "@/features/patients";
import { fmt, formatDateTime } from "@/lib/format";
import { useAnalysis, useRecording, useResult, type AnalysisResult } from "../api/sessions";
import { excludedFlagsOf } from "../flags";
import { configName, ComparePanel } from "./compare-panel";
import { FreezingSummary } from "./freezing";
import { PelvisRotationNote } from "./pelvis-rotation";
import { BiasCharts, StepLengthChart, TiltChart } from "./session-charts";
import { CoverageNotice, FlagLegend, MetricsCards, SessionFlagNotes, StepsTable } from "./session-tables";

function Results({ result }: { result: AnalysisResult }) {
  const excluded = useMemo(() => excludedFlagsOf(result.metrics), [result.metrics]);
  return (
    <>
      <section className="card" aria-labelledby="metrics-title">
        <h2 id="metrics-title">Metrics</h2>
        <CoverageNotice metrics={result.metrics} coverage={result.coverage} />
        <MetricsCards
          metrics={result.metrics}
          coverage={result.coverage}
          steps={result.steps}
          sensors={result.analysis.sensors}
        />
        {result.warnings.length > 0 && (
          <div className="notice">
            <p>Findings of the import and the analysis:</p>
            <ul>
              {result.warnings.map((w) => (
                <li key={w}>{w}</li>
              ))}
            </ul>
          </div>
        )}
        <PelvisRotationNote metrics={result.metrics} sensors={result.analysis.sensors} />
      </section>
      <section className="card" aria-labelledby="freezing-title">
        <h2 id="freezing-title">Freezing of gait</h2>
        <FreezingSummary freezing={result.freezing} />
      </section>
      <section className="card" aria-labelledby="tilt-title">
        <h2 id="tilt-title">Segment angles</h2>
        <TiltChart traces={result.traces} freezing={result.freezing} />
      </section>
      <section className="card" aria-labelledby="bias-title">
        <h2 id="bias-title">Sensor bias estimates</h2>
        <BiasCharts traces={result.traces} />
      </section>
      <section className="card" aria-labelledby="steps-title">
        <h2 id="steps-title">Step lengths</h2>
        <SessionFlagNotes steps={result.steps} sensors={result.analysis.sensors} />
        <StepLengthChart
          steps={result.steps}
          sensors={result.analysis.sensors}
          excludedFlags={excluded}
          freezing={result.freezing}
        />
        <FlagLegend steps={result.steps} excludedFlags={excluded} />
        <p>
          <a
            href={apiPath("/api/v1/analyses/{analysis_id}/steps.csv", { path: { analysis_id: result.analysis.id } })}
            download
          >
            Download the step table (CSV)
          </a>
        </p>
        <StepsTable steps={result.steps} excludedFlags={excluded} />
      </section>
    </>
  );
}

/**
 * Whose session it is, in the heading: " — Ada Example · 1 Mar 2026, 10:00 · medication ON" (patient, visit
 * date and condition), so a page opened from a link or a printout cannot be taken for another patient's.
 * Plain text (a link in a heading is no touch target): the patient's page is linked under it.
 */
function SessionOf({ visitId }: { visitId: string | undefined }) {
  const visit = useVisit(visitId ?? "", visitId !== undefined);
  const patient = usePatient(visit.data?.patient_id ?? "", visit.data !== undefined);
  if (!visit.data) return null;
  const name = patient.data?.name;
  return (
    <span className="page-head__of">
      {" — "}
      {name ?? "…"} · {formatDateTime(visit.data.visit_at)}
      {visit.data.condition ? ` · ${visit.data.condition}` : ""}
    </span>
  );
}

/** " · Ada Example's page": the patient's page, one link from the session (the same queries as the heading). */
function PatientLink({ visitId }: { visitId: string }) {
  const visit = useVisit(visitId);
  const patient = usePatient(visit.data?.patient_id ?? "", visit.data !== undefined);
  if (!visit.data) return null;
  return (
    <>
      {" · "}
      <Link to={`/patients/${visit.data.patient_id}`}>
        {patient.data ? `${patient.data.name}'s page` : "the patient's page"}
      </Link>
    </>
  );
}

/** The session page of one analysis: status while it runs, then metrics, angles, biases and steps. */
export function SessionView({ analysisId }: { analysisId: string }) {
  const analysis = useAnalysis(analysisId);
  const done = analysis.data?.status === "done";
  const result = useResult(analysisId, done);
  const recording = useRecording(analysis.data?.recording_id);
  const a = analysis.data;
  useEffect(() => {
    if (a) document.title = `Session · ${configName(a.sensors, a.thigh, a.method)} · GaitLab`;
  }, [a]);

  if (analysis.isPending) return <Spinner label="Loading the analysis…" />;
  if (analysis.isError) return <ErrorMessage error={analysis.error} title="Could not load the analysis" />;
  const current = analysis.data;
  return (
    <div className="stack">
      <header className="page-head">
        <h1>
          Session · {configName(current.sensors, current.thigh, current.method)}
          <SessionOf visitId={recording.data?.visit_id} />
        </h1>
        {recording.data && (
          <p className="muted">
            {recording.data.filename} · {fmt(recording.data.duration_s, 0)} s at{" "}
            {fmt(recording.data.sample_rate_hz, 0)} Hz · uploaded {formatDateTime(recording.data.uploaded_at)} ·{" "}
            <Link to={`/visits/${recording.data.visit_id}`}>the visit</Link>
            <PatientLink visitId={recording.data.visit_id} />
          </p>
        )}
      </header>
      {current.status !== "done" && (
        <section className="card" aria-live="polite">
          {current.status === "failed" ? (
            <ErrorMessage
              error={{ error: "analysis_failed", detail: current.error ?? "the analysis failed" }}
              title="The analysis failed"
            />
          ) : (
            <>
              <p>
                The analysis is {current.status}: {Math.round(current.progress * 100)}%
              </p>
              <progress max={100} value={Math.round(current.progress * 100)} aria-label="Analysis progress" />
            </>
          )}
        </section>
      )}
      {done && result.isPending && <Spinner label="Loading the results…" />}
      {result.isError && <ErrorMessage error={result.error} title="Could not load the results" />}
      {result.data && <Results result={result.data} />}
      <ComparePanel analysis={current} />
    </div>
  );
}
