import { Link } from "react-router";
import { apiPath } from "@/api/paths";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { fmt, formatDateTime } from "@/lib/format";
import { configName, tooFewSensors } from "@/lib/configurations";
import {
  useRecordingAnalyses,
  useStartAnalysis,
  useVisitRecordings,
  type Analysis,
  type Recording,
} from "../api/sessions";
import { analysisRun } from "../analysis-run";
import { nextAnalysis } from "../next-analysis";

function AnalysisItem({ analysis, latest }: { analysis: Analysis; latest: boolean }) {
  const name = configName(analysis.sensors, analysis.thigh, analysis.method);
  return (
    <li>
      <Link to={`/analyses/${analysis.id}`}>{name}</Link> · {analysis.status}
      {analysis.status === "running" || analysis.status === "queued"
        ? ` ${String(Math.round(analysis.progress * 100))}%`
        : ""}
      {analysis.error ? ` · ${analysis.error}` : ""}
      <span className="muted">
        {" "}
        · {analysisRun(analysis)}
        {latest ? " · latest of this configuration" : ""}
      </span>
    </li>
  );
}

/** Ids of the newest analysis of each configuration that has been run more than once (the list is newest first). */
function latestOfRepeated(analyses: Analysis[]): Set<string> {
  const key = (a: Analysis) => `${String(a.sensors)}|${a.thigh ?? ""}|${a.method}`;
  const count = new Map<string, number>();
  for (const a of analyses) count.set(key(a), (count.get(key(a)) ?? 0) + 1);
  const seen = new Set<string>();
  const latest = new Set<string>();
  for (const a of analyses) {
    if ((count.get(key(a)) ?? 0) > 1 && !seen.has(key(a))) latest.add(a.id);
    seen.add(key(a));
  }
  return latest;
}

/** "Analyse" / "Retry" for a recording without a finished analysis (none is a dead end). */
function StartAnalysis({ recording, analyses, visitId }: { recording: Recording; analyses: Analysis[]; visitId: string }) {
  const start = useStartAnalysis(recording.id);
  const next = nextAnalysis(recording, analyses);
  if (next === null) return null;
  if (next.kind === "too_few_sensors") {
    return (
      <p className="notice">
        {tooFewSensors(next.count)} <Link to={`/visits/${visitId}/upload`}>Upload another recording</Link> for this
        visit.
      </p>
    );
  }
  if (next.kind === "unmapped") {
    return (
      <p className="notice">
        No sensor is proposed for both shanks: <Link to={`/visits/${visitId}/upload`}>upload the file again</Link>{" "}
        to choose its sensors&apos; locations (the same bytes reuse this recording).
      </p>
    );
  }
  const verb = next.kind === "retry" ? "Retry" : "Analyse";
  return (
    <div>
      <p>
        <button
          type="button"
          className="button button--primary"
          disabled={start.isPending || start.isSuccess}
          onClick={() => start.mutate({ ...next.body, visit_id: visitId })}
        >
          {start.isPending ? "Starting…" : `${verb} · ${next.config}`}
        </button>
      </p>
      {start.isError && <ErrorMessage error={start.error} title="The analysis could not be started" />}
    </div>
  );
}

function RecordingAnalyses({ recording, visitId }: { recording: Recording; visitId: string }) {
  const analyses = useRecordingAnalyses(recording.id);
  if (analyses.isPending) return <Spinner label="Loading analyses…" />;
  if (analyses.isError) return <ErrorMessage error={analyses.error} title="Could not load the analyses" />;
  const latest = latestOfRepeated(analyses.data.items);
  return (
    <>
      {analyses.data.items.length === 0 ? (
        <p className="muted">Not analysed yet.</p>
      ) : (
        <ul className="list">
          {analyses.data.items.map((a) => (
            <AnalysisItem key={a.id} analysis={a} latest={latest.has(a.id)} />
          ))}
        </ul>
      )}
      <StartAnalysis recording={recording} analyses={analyses.data.items} visitId={visitId} />
    </>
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
            {r.format} · {fmt(r.duration_s, 0)} s · {r.sensors.length} {r.sensors.length === 1 ? "sensor" : "sensors"} · uploaded {formatDateTime(r.uploaded_at)}{" "}
            · <a href={apiPath("/api/v1/recordings/{recording_id}/raw", { path: { recording_id: r.id } })}>raw file</a>
          </p>
          <RecordingAnalyses recording={r} visitId={visitId} />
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
