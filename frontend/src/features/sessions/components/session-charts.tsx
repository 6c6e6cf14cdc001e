import type { Layout, PlotData } from "plotly.js-dist-min";
import { useId, useMemo, useState } from "react";
import { FLAG_COLOR, LineChart, ScatterChart, SEGMENT_COLORS, SIDE_COLORS } from "@/components/charts";
import type { AnalysisResult, Step } from "../api/sessions";
import { describeFlags, isExcluded } from "../flags";
import { type Freezing, freezingLayout } from "./freezing";

type Traces = AnalysisResult["traces"];

export const SEGMENT_ORDER = ["left_thigh", "left_shank", "right_thigh", "right_shank"];

export function segmentLabel(loc: string): string {
  return loc.replace("_", " ");
}

export function orderedSegments(traces: Traces): string[] {
  return Object.keys(traces.segments).sort((a, b) => SEGMENT_ORDER.indexOf(a) - SEGMENT_ORDER.indexOf(b));
}

/** Index of the trace sample closest to time t (time_s is sorted). */
export function nearestIndex(time: (number | null)[], t: number): number {
  let lo = 0;
  let hi = time.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if ((time[mid] ?? -Infinity) < t) lo = mid + 1;
    else hi = mid;
  }
  if (lo > 0 && Math.abs((time[lo - 1] ?? Infinity) - t) < Math.abs((time[lo] ?? Infinity) - t)) return lo - 1;
  return lo;
}

/** The tilt traces (one per segment) plus one heel-strike marker trace per side, on that side's shank. */
export function tiltTraces(traces: Traces): PlotData[] {
  const segments = orderedSegments(traces);
  const data: PlotData[] = segments.map((loc) => {
    const seg = traces.segments[loc];
    return {
      name: `${segmentLabel(loc)}${seg?.predicted ? " (predicted)" : ""}`,
      x: traces.time_s,
      y: seg?.tilt_deg ?? [],
      line: { color: SEGMENT_COLORS[loc] ?? "#333", width: 1.5, dash: seg?.predicted ? "dash" : "solid" },
      hovertemplate: `${segmentLabel(loc)} %{y:.1f}° at %{x:.2f} s<extra></extra>`,
    };
  });
  for (const side of ["left", "right"] as const) {
    const strikes = (traces.heel_strikes_s[side] ?? []).filter((t): t is number => t !== null);
    const shank = traces.segments[`${side}_shank`]?.tilt_deg ?? [];
    data.push({
      type: "scatter",
      mode: "markers",
      name: `${side} heel strikes`,
      x: strikes,
      y: strikes.map((t) => shank[nearestIndex(traces.time_s, t)] ?? null),
      marker: { color: SIDE_COLORS[side], size: 8, symbol: side === "left" ? "triangle-up" : "triangle-down" },
      hovertemplate: `${side} heel strike at %{x:.2f} s<extra></extra>`,
    });
  }
  return data;
}

/** Strides the tilt chart opens on: a long walk drawn whole is a solid block of colour. */
export const TILT_WINDOW_STRIDES = 4;
const TILT_WINDOW_FALLBACK_S = 10;
const WINDOW_HINT = ` The chart opens on the first ${String(TILT_WINDOW_STRIDES)} strides: move or widen the window with the slider below it, drag across the plot to zoom, double-click to see the whole walk.`;

/**
 * The time window the tilt chart opens on, [start, end] in s: the first few strides (from one second before
 * the first heel strike to one second after the fifth of that side), or the first 10 s without heel strikes.
 * Undefined when the whole recording is no longer than that: it is shown whole.
 */
export function tiltWindow(traces: Traces): [number, number] | undefined {
  const times = traces.time_s.filter((t): t is number => t !== null);
  const first = times[0];
  const last = times[times.length - 1];
  if (first === undefined || last === undefined) return undefined;
  const strides = (["left", "right"] as const)
    .map((side) => (traces.heel_strikes_s[side] ?? []).filter((t): t is number => t !== null))
    .filter((hs) => hs.length > TILT_WINDOW_STRIDES);
  const start = strides.length > 0 ? Math.max(first, Math.min(...strides.map((hs) => hs[0] ?? first)) - 1) : first;
  const end =
    strides.length > 0
      ? Math.max(...strides.map((hs) => hs[TILT_WINDOW_STRIDES] ?? last)) + 1
      : first + TILT_WINDOW_FALLBACK_S;
  return end >= last ? undefined : [start, end];
}

/** The tilt chart's x axis: the window with a range slider below (the whole walk in miniature). */
export function tiltAxis(window: [number, number] | undefined): Partial<Layout> {
  return window ? { xaxis: { range: [...window], rangeslider: { visible: true, thickness: 0.12 } } } : {};
}

export function TiltChart({ traces, freezing }: { traces: Traces; freezing?: Freezing | null | undefined }) {
  const data = useMemo(() => tiltTraces(traces), [traces]);
  const window = useMemo(() => tiltWindow(traces), [traces]);
  // A window of a few strides with a range slider to move or widen it; dragging zooms, a double click
  // shows the whole walk.
  const layout = useMemo(() => ({ ...freezingLayout(freezing), ...tiltAxis(window) }), [freezing, window]);
  const segments = orderedSegments(traces);
  return (
    <LineChart
      name="tilt"
      label={`Segment tilt over time (${String(segments.length)} segments, heel strikes marked)`}
      description={`Tilt of each segment from the vertical, positive when the lower end is forward. Triangles mark heel strikes (▲ left, ▼ right). A dashed line is a thigh predicted by the 3-sensor configuration. Shaded bands are freezing-of-gait episodes.${window ? WINDOW_HINT : ""}`}
      data={data}
      layout={layout}
      xTitle="time (s)"
      yTitle="tilt (°)"
      height={window ? 440 : 380}
    />
  );
}

/** Bias estimates of one segment: accelerometer (m/s²) and gyroscope (°/s), each on its own axis. */
export function BiasCharts({ traces }: { traces: Traces }) {
  const id = useId();
  const segments = orderedSegments(traces).filter(
    (loc) => Object.keys(traces.segments[loc]?.bias ?? {}).length > 0,
  );
  const [segment, setSegment] = useState(segments[0] ?? "");
  const bias = useMemo(() => traces.segments[segment]?.bias ?? {}, [traces, segment]);
  const acc = useMemo<PlotData[]>(
    () =>
      (["acc_x_mps2", "acc_y_mps2"] as const).map((key, i) => ({
        name: key === "acc_x_mps2" ? "accelerometer x" : "accelerometer y",
        x: traces.time_s,
        y: bias[key] ?? [],
        line: { color: i === 0 ? "#0b5cad" : "#1b7f4b", width: 1.5 },
      })),
    [bias, traces.time_s],
  );
  const gyr = useMemo<PlotData[]>(
    () => [{ name: "gyroscope z", x: traces.time_s, y: bias["gyr_z_dps"] ?? [], line: { color: "#7a3fa0" } }],
    [bias, traces.time_s],
  );
  if (segments.length === 0) return <p className="muted">No bias estimates in this analysis.</p>;
  return (
    <div>
      <div className="field field--inline">
        <label htmlFor={`${id}-segment`}>Segment</label>
        <select id={`${id}-segment`} value={segment} onChange={(e) => setSegment(e.target.value)}>
          {segments.map((loc) => (
            <option key={loc} value={loc}>
              {segmentLabel(loc)}
            </option>
          ))}
        </select>
      </div>
      <div className="chart-grid">
        <LineChart
          name="bias-acc"
          label={`Accelerometer bias, ${segmentLabel(segment)}`}
          description="The accelerometer bias the filter estimated along the sensor's x and y axes, over time."
          data={acc}
          xTitle="time (s)"
          yTitle="bias (m/s²)"
          height={260}
        />
        <LineChart
          name="bias-gyr"
          label={`Gyroscope bias, ${segmentLabel(segment)}`}
          description="The gyroscope bias the filter estimated about the sensor's z axis (the sagittal rotation axis), over time."
          data={gyr}
          xTitle="time (s)"
          yTitle="bias (°/s)"
          height={260}
        />
      </div>
    </div>
  );
}

/**
 * One trace per side (● left, ■ right, each in its side's colour) of the steps in the means, and one trace of
 * the flagged steps kept out of them (red ✕, the side and the reason on hover). Each trace has one marker
 * style, so the legend shows each as it is drawn (Plotly draws a legend entry with its trace's first point).
 */
export function stepTraces(steps: readonly Step[], excludedFlags?: ReadonlySet<string>): PlotData[] {
  const traces: PlotData[] = (["left", "right"] as const).map((side) => {
    const mine = steps.filter((s) => s.side === side && !isExcluded(s.flags, excludedFlags));
    return {
      type: "scatter",
      mode: "markers",
      name: `${side} steps`,
      x: mine.map((s) => s.heel_strike_s),
      y: mine.map((s) => s.length_m),
      customdata: mine.map(() => side),
      text: mine.map((s) => describeFlags(s.flags, excludedFlags)),
      hovertemplate: `${side} step at %{x:.2f} s: %{y:.3f} m<br>%{text}<extra></extra>`,
      marker: { size: 7, symbol: side === "left" ? "circle" : "square", color: SIDE_COLORS[side] },
    };
  });
  const flagged = steps.filter((s) => isExcluded(s.flags, excludedFlags));
  if (flagged.length > 0) {
    traces.push({
      type: "scatter",
      mode: "markers",
      name: "flagged steps (not in the means)",
      x: flagged.map((s) => s.heel_strike_s),
      y: flagged.map((s) => s.length_m),
      customdata: flagged.map((s) => s.side),
      text: flagged.map((s) => describeFlags(s.flags, excludedFlags)),
      hovertemplate: `%{customdata} step at %{x:.2f} s: %{y:.3f} m<br>%{text}<extra></extra>`,
      marker: { size: 10, symbol: "x-open", color: FLAG_COLOR },
    });
  }
  return traces;
}

/** The step chart's warning when the shank sensors shared no clock. */
export const UNSYNCHRONISED_NOTE =
  "The shank sensors did not share a clock: each left + right pair (one stride) is right, but how a stride splits into its left and its right step is not known — do not read the two rows of points as each foot's step length or as an asymmetry.";

export function StepLengthChart({
  steps,
  excludedFlags,
  freezing,
}: {
  steps: readonly Step[];
  excludedFlags?: ReadonlySet<string> | undefined;
  freezing?: Freezing | null | undefined;
}) {
  const data = useMemo(() => stepTraces(steps, excludedFlags), [steps, excludedFlags]);
  const layout = useMemo(() => freezingLayout(freezing), [freezing]);
  // without a common clock the left/right split of each stride is unknown (the session's means say "–"):
  // the chart says so before anyone reads the two bands as a 30/90 cm asymmetry
  const noSplit = steps.length > 0 && steps.every((s) => s.flags.includes("unsynchronised"));
  const unsplit = noSplit ? `${UNSYNCHRONISED_NOTE} ` : "";
  return (
    <ScatterChart
      name="steps"
      label={`Step length per step, left and right (${String(steps.length)} steps)`}
      description={`${unsplit}● left, ■ right; a red ✕ is a flagged step kept out of the means (see the flags below). Shaded bands are freezing-of-gait episodes. The table of steps below lists every value.`}
      data={data}
      layout={layout}
      xTitle="heel strike time (s)"
      yTitle="step length (m)"
      height={320}
    />
  );
}
