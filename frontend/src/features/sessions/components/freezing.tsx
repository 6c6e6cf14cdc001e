import type { Layout, Shape } from "plotly.js-dist-min";
import { fmt } from "@/lib/format";
import type { AnalysisResult } from "../api/sessions";

export type Freezing = NonNullable<AnalysisResult["freezing"]>;

export const FREEZING_COLOR = "#7a3fa0";

/** One shaded band per freezing-of-gait episode, across the whole height of a time chart (behind the data). */
export function freezingShapes(freezing: Freezing | null | undefined): Shape[] {
  return (freezing?.episodes ?? []).map((e) => ({
    type: "rect",
    xref: "x",
    yref: "paper",
    x0: e.start_s,
    x1: e.end_s,
    y0: 0,
    y1: 1,
    fillcolor: FREEZING_COLOR,
    opacity: 0.15,
    layer: "below",
    line: { width: 0 },
  }));
}

/** The chart layout with the episodes shaded (no shapes when there is nothing to shade). */
export function freezingLayout(freezing: Freezing | null | undefined): Partial<Layout> {
  return { shapes: freezingShapes(freezing) };
}

/** The session's freezing of gait in numbers and one line per episode (times from the recording's start). */
export function FreezingSummary({ freezing }: { freezing: Freezing | null | undefined }) {
  if (!freezing) return <p className="muted">This analysis ran without the freezing-of-gait detector.</p>;
  if (freezing.n_episodes === 0) {
    return <p>No freezing of gait detected in this recording (detector {freezing.model_version}).</p>;
  }
  return (
    <div>
      <ul className="metric-cards" aria-label="Freezing of gait">
        {[
          { label: "Time frozen", value: `${fmt(freezing.percent_time_frozen, 1)} %` },
          { label: "Episodes", value: String(freezing.n_episodes) },
          { label: "Mean episode", value: `${fmt(freezing.mean_duration_s, 1)} s` },
          { label: "Longest episode", value: `${fmt(freezing.longest_duration_s, 1)} s` },
        ].map((c) => (
          <li key={c.label} className="metric-card">
            <span className="metric-card__label">{c.label}</span>
            <span className="metric-card__value">{c.value}</span>
          </li>
        ))}
      </ul>
      <p className="muted">
        Shaded in the charts below. Steps inside an episode ({String(freezing.n_steps_freezing)}) are flagged; they
        still count in the means. Detected from the shank sensors (detector {freezing.model_version}, not yet
        validated on patients it was not trained on); review against the video or the clinical test before acting on
        it.
      </p>
      <ol aria-label="Freezing episodes">
        {freezing.episodes.map((e) => (
          <li key={e.start_s}>
            {fmt(e.start_s, 1)}–{fmt(e.end_s, 1)} s ({fmt(e.duration_s, 1)} s)
          </li>
        ))}
      </ol>
    </div>
  );
}
