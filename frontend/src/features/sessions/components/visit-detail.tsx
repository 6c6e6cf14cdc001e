import { Link } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { fmt, formatDateTime } from "@/lib/format";
import { useRecordingAnalyses, useVisitRecordings, type Analysis } from "../api/sessions";
import { configName } from "./compare-panel";

function AnalysisItem({ analysis }: { analysis: Analysis }) {
  const name = configName(analysis.sensors, analysis.thigh, analysis.method);
  return (
    <li>
      <Link to={`/analyses/${analysis.id}`}>{name}</Link> · {analysis.status}
      {analysis.status === "running" || analysis.status === "queued"
        ? ` ${String(Math.round(analysis.progress * 100))}%`
        : ""}
      {analysis.error ? ` · ${analysis.error}` : ""}
    </li>
  );
}

function RecordingAnalyses({ recordingId }: { recordingId: string }) {
  const analyses = useRecordingAnalyses(recordingId);
  if (analyses.isPending) return <Spinner label="Loading analyses…" />;
  if (analyses.isError) return <ErrorMessage error={analyses.error} title="Could not load the analyses" />;
  if (analyses.data.items.length === 0) return <p className="muted">Not analysed yet.</p>;
  return (
    <ul className="list">
      {analyses.data.items.map((a) => (
        <AnalysisItem key={a.id} analysis={a} />
      ))}
    </ul>
  );
}

/** Recordings of a visit with their analyses (each opens its session page). */
export function VisitRecordings({ visitId }: { visitId: string }) {
  const recordings = useVisitRecordings(visitId);
  return (
    <section className="card" aria-labelledby="recordings-title">
      <h2 id="recordings-title">Recordings</h2>
      {recordings.isPending && <Spinner label="Loading recordings…" />}
      {recordings.isError && <ErrorMessage error={recordings.error} title="Could not load the recordings" />}
      {recordings.data?.items.length === 0 && <p className="muted">No recording uploaded yet.</p>}
      {recordings.data?.items.map((r) => (
        <article key={r.id} className="recording">
          <h3>{r.filename}</h3>
          <p className="muted">
            {r.format} · {fmt(r.duration_s, 0)} s · {r.sensors.length} sensors · uploaded {formatDateTime(r.uploaded_at)}{" "}
            · <a href={`/api/v1/recordings/${r.id}/raw`}>raw file</a>
          </p>
          <RecordingAnalyses recordingId={r.id} />
        </article>
      ))}
      <p>
        <Link className="button button--primary" to={`/visits/${visitId}/upload`}>
          Upload a recording
        </Link>
      </p>
    </section>
  );
}
