import { useId } from "react";
import { Link, useNavigate } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { configName, possibleConfigurations, type Configuration } from "@/lib/configurations";
import { fmt } from "@/lib/format";
import { CLINICAL_METHODS, methodLabel } from "@/lib/methods";
import { useComparison, useReanalyze, useRecordingAnalyses, type Analysis } from "../api/sessions";

const METHODS = CLINICAL_METHODS.map((value) => ({ value, label: methodLabel(value) }));

export { configName };

function sameConfig(a: Analysis, c: Configuration, method: string): boolean {
  return a.sensors === c.sensors && (a.thigh ?? null) === c.thigh && a.method === method;
}

const METRIC_LABELS: Record<string, string> = {
  step_length_m: "Step length (m)",
  step_length_left_m: "Step length, left (m)",
  step_length_right_m: "Step length, right (m)",
  stride_length_m: "Stride length (m)",
  step_time_s: "Step time (s)",
  double_support_pct: "Double support (%)",
  gait_speed_mps: "Gait speed (m/s)",
  cadence_spm: "Cadence (steps/min)",
  step_length_asymmetry_pct: "Step length asymmetry (%)",
  gait_asymmetry_pct: "Gait asymmetry (%)",
  n_steps: "Steps",
};

/** Decimals of each metric, as on the session's metric tiles; 3 for a metric not listed. */
const METRIC_DIGITS: Record<string, number> = {
  step_length_m: 3,
  step_length_left_m: 3,
  step_length_right_m: 3,
  stride_length_m: 3,
  step_time_s: 3,
  double_support_pct: 1,
  gait_speed_mps: 2,
  cadence_spm: 1,
  step_length_asymmetry_pct: 1,
  gait_asymmetry_pct: 1,
  n_steps: 0,
};

/** A side-by-side value (or spread) rounded as the session's metric tiles round that metric. */
export function formatMetric(metric: string, value: number | null | undefined): string {
  return fmt(value, METRIC_DIGITS[metric] ?? 3);
}

/**
 * One line on the paper's method: it is the published reference method, and how far its step length is from
 * the improved estimator's on this recording (same configuration when there is one). Undefined without both.
 */
export function paperNote(
  analyses: readonly Pick<Analysis, "id" | "sensors" | "thigh" | "method">[],
  stepLength: Readonly<Record<string, number | null | undefined>> | undefined,
  shownId?: string,
): string | undefined {
  const papers = analyses.filter((a) => a.method === "paper");
  const paper = papers.find((a) => a.id === shownId) ?? papers[0];
  if (!paper || !stepLength) return undefined;
  const defaults = analyses.filter((a) => a.method === "best");
  const best = defaults.find((a) => a.sensors === paper.sensors && a.thigh === paper.thigh) ?? defaults[0];
  const p = stepLength[paper.id];
  const b = best ? stepLength[best.id] : undefined;
  const reference = "The paper's method is the published reference method (Nouriani, McGovern & Rajamani)";
  if (p == null || b == null) return `${reference}; GaitLab's improved estimator is more accurate.`;
  const diff = p - b;
  return `${reference}: on this recording its step length is ${p.toFixed(2)} m, ${Math.abs(diff).toFixed(2)} m ${diff < 0 ? "shorter" : "longer"} than the improved estimator's ${b.toFixed(2)} m. Trends and reports show the method chosen in the clinic's settings (the improved estimator unless changed).`;
}

/**
 * Toggle between the 2-, 3- and 4-sensor results and the paper's method against the default, on the same
 * recording: open an existing analysis, or queue the missing one (re-analysis), then compare side by side.
 */
export function ComparePanel({ analysis }: { analysis: Analysis }) {
  const id = useId();
  const navigate = useNavigate();
  const mapping = analysis.parameters.mapping ?? {};
  const configs = possibleConfigurations(Object.values(mapping));
  const analyses = useRecordingAnalyses(analysis.recording_id);
  const reanalyze = useReanalyze(analysis.id, analysis.recording_id);
  const doneIds = (analyses.data?.items ?? []).filter((a) => a.status === "done").map((a) => a.id);
  const comparison = useComparison(analysis.recording_id, doneIds);
  const columns = comparison.data?.analyses ?? [];
  const note = paperNote(
    columns.length ? columns : [analysis],
    comparison.data?.rows.find((r) => r.metric === "step_length_m")?.values,
    analysis.id,
  );

  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Compare configurations and methods</h2>
      <p className="muted">
        The same recording analysed with fewer sensors or with the paper&apos;s method. Results are never
        overwritten: each run is a new analysis.
      </p>
      {analyses.isError && <ErrorMessage error={analyses.error} title="Could not load the analyses" />}
      <div className="table-wrap">
        <table className="table">
          <thead>
            <tr>
              <th scope="col">Configuration</th>
              {METHODS.map((m) => (
                <th scope="col" key={m.value}>
                  {m.label.charAt(0).toUpperCase() + m.label.slice(1)}
                </th>
              ))}
            </tr>
          </thead>
          <tbody>
            {configs.map((c) => (
              <tr key={c.key}>
                <th scope="row">{c.label}</th>
                {METHODS.map((m) => {
                  const existing = analyses.data?.items.find((a) => sameConfig(a, c, m.value));
                  const name = configName(c.sensors, c.thigh, m.value);
                  let cell;
                  if (existing?.id === analysis.id) {
                    cell = <strong aria-current="true">shown</strong>;
                  } else if (existing?.status === "done") {
                    cell = (
                      <button
                        type="button"
                        className="button button--secondary"
                        aria-label={`Show ${name}`}
                        onClick={() => void navigate(`/analyses/${existing.id}`)}
                      >
                        Show
                      </button>
                    );
                  } else if (existing && existing.status !== "failed") {
                    cell = (
                      <span role="status">
                        {existing.status} {Math.round(existing.progress * 100)}%
                      </span>
                    );
                  } else {
                    cell = (
                      <button
                        type="button"
                        className="button button--secondary"
                        aria-label={`Run ${name}`}
                        disabled={reanalyze.isPending || !analyses.data}
                        onClick={() =>
                          reanalyze.mutate({
                            sensors: c.sensors,
                            method: m.value,
                            ...(c.thigh ? { thigh: c.thigh } : {}),
                          })
                        }
                      >
                        {existing?.status === "failed" ? "Failed — run again" : "Run"}
                      </button>
                    );
                  }
                  return <td key={m.value}>{cell}</td>;
                })}
              </tr>
            ))}
          </tbody>
        </table>
      </div>
      {reanalyze.isError && <ErrorMessage error={reanalyze.error} title="Could not queue the analysis" />}
      {note && (
        <p className="notice" role="note" data-testid="paper-note">
          {note}
        </p>
      )}
      {comparison.data && columns.length > 1 && (
        <div className="table-wrap">
          <table className="table table--compact">
            <caption>Side by side (newest finished analysis of each configuration)</caption>
            <thead>
              <tr>
                <th scope="col">Metric</th>
                {columns.map((a) => (
                  <th scope="col" key={a.id}>
                    <Link to={`/analyses/${a.id}`}>{configName(a.sensors, a.thigh, a.method)}</Link>
                  </th>
                ))}
                <th scope="col">Spread (max − min)</th>
              </tr>
            </thead>
            <tbody>
              {comparison.data.rows.map((row) => (
                <tr key={row.metric}>
                  <th scope="row">{METRIC_LABELS[row.metric] ?? row.metric}</th>
                  {columns.map((a) => (
                    <td key={a.id}>{formatMetric(row.metric, row.values[a.id])}</td>
                  ))}
                  <td>{formatMetric(row.metric, row.spread)}</td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
    </section>
  );
}
