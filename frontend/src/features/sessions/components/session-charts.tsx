import type { Layout, PlotData } from "plotly.js-dist-min";
import { useCallback, useId, useMemo, useState } from "react";
import { FLAG_COLOR, LineChart, ScatterChart, SEGMENT_COLORS, SIDE_COLORS } from "@/components/charts";
import type { AnalysisResult, Step } from "../api/sessions";
import {
  describeFlags,
  isExcluded,
  SESSION_FLAG_NOTES,
  splitUnknown,
  storedWithoutStrides,
  stridesMeasured,
} from "../flags";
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
const WINDOW_HINT = ` The chart opens on the first ${String(TILT_WINDOW_STRIDES)} strides: move or widen the window with the buttons below the chart or the slider below the plot, drag across the plot to zoom, double-click to see the whole walk.`;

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
export function tiltAxis(window: [number, number] | null | undefined, slider = window != null): Partial<Layout> {
  const rangeslider = { visible: true, thickness: 0.12 };
  if (window) return { xaxis: { range: [...window], rangeslider } };
  return slider ? { xaxis: { autorange: true, rangeslider } } : {};
}

export type WindowAction = "earlier" | "later" | "wider" | "narrower";

/** Shortest window the keyboard controls narrow to (s). */
const MIN_WINDOW_S = 1;
/** A step moves the window by half its width; widening or narrowing scales it by this factor about its centre. */
const ZOOM_FACTOR = 1.5;

/**
 * The tilt chart's window after one keyboard action, [start, end] in s, kept inside the walk `[first, last]`;
 * null when it would cover the whole walk. `window` null is the whole walk.
 */
export function moveWindow(
  window: readonly [number, number] | null,
  walk: readonly [number, number],
  action: WindowAction,
): [number, number] | null {
  const [first, last] = walk;
  const [start, end] = window ?? walk;
  const width = end - start;
  const clampShift = (s: number): [number, number] => {
    const lo = Math.min(Math.max(first, s), last - width);
    return [lo, lo + width];
  };
  if (action === "earlier") return window ? clampShift(start - width / 2) : null;
  if (action === "later") return window ? clampShift(start + width / 2) : null;
  const centre = (start + end) / 2;
  const next = action === "wider" ? width * ZOOM_FACTOR : Math.max(MIN_WINDOW_S, width / ZOOM_FACTOR);
  if (next >= last - first) return null;
  const lo = Math.min(Math.max(first, centre - next / 2), last - next);
  return [lo, lo + next];
}

/** "Showing 12.0 to 20.5 s of a 95.0 s walk." — what the window controls announce. */
export function describeWindow(window: readonly [number, number] | null, walk: readonly [number, number]): string {
  const total = `${(walk[1] - walk[0]).toFixed(1)} s walk`;
  if (!window) return `Showing the whole ${total}.`;
  return `Showing ${window[0].toFixed(1)} to ${window[1].toFixed(1)} s of a ${total}.`;
}

const BUTTON = "button button--secondary";

function sameWindow(a: readonly [number, number] | null, b: readonly [number, number] | null): boolean {
  if (a === null || b === null) return a === b;
  return Math.abs(a[0] - b[0]) < 1e-6 && Math.abs(a[1] - b[1]) < 1e-6;
}

export function TiltChart({ traces, freezing }: { traces: Traces; freezing?: Freezing | null | undefined }) {
  const id = useId();
  const data = useMemo(() => tiltTraces(traces), [traces]);
  const opening = useMemo(() => tiltWindow(traces), [traces]);
  const walk = useMemo<[number, number]>(() => {
    const times = traces.time_s.filter((t): t is number => t !== null);
    return [times[0] ?? 0, times[times.length - 1] ?? 0];
  }, [traces]);
  // The window shown, null for the whole walk. The slider, a drag or a double click on the plot (mouse) and
  // the buttons below (keyboard) all set it, so the buttons move on from wherever the mouse left the window.
  const [view, setView] = useState<[number, number] | null>(opening ?? null);
  const [shownFor, setShownFor] = useState(traces);
  if (shownFor !== traces) {
    setShownFor(traces);
    setView(opening ?? null);
  }
  const onRange = useCallback((range: [number, number] | null) => {
    setView((old) => (sameWindow(old, range) ? old : range));
  }, []);
  const layout = useMemo(
    () => ({ ...freezingLayout(freezing), ...tiltAxis(view, opening !== undefined) }),
    [freezing, view, opening],
  );
  const segments = orderedSegments(traces);
  const act = (action: WindowAction) => setView((old) => moveWindow(old, walk, action));
  return (
    <>
      <LineChart
        name="tilt"
        label={`Segment tilt over time (${String(segments.length)} segments, heel strikes marked)`}
        description={`Tilt of each segment from the vertical, positive when the lower end is forward. Triangles mark heel strikes (▲ left, ▼ right). A dashed line is a thigh predicted by the 3-sensor configuration. Shaded bands are freezing-of-gait episodes.${opening ? WINDOW_HINT : ""}`}
        data={data}
        layout={layout}
        xTitle="time (s)"
        yTitle="tilt (°)"
        height={opening ? 440 : 380}
        onXRangeChange={onRange}
      />
      {opening && (
        <div className="window-controls" role="group" aria-labelledby={`${id}-window`}>
          <span id={`${id}-window`} className="muted">
            Time window of the tilt chart:
          </span>
          <button type="button" className={BUTTON} onClick={() => act("earlier")} disabled={!view || view[0] <= walk[0]}>
            ◀ Earlier
          </button>
          <button type="button" className={BUTTON} onClick={() => act("later")} disabled={!view || view[1] >= walk[1]}>
            Later ▶
          </button>
          <button
            type="button"
            className={BUTTON}
            onClick={() => act("narrower")}
            disabled={view !== null && view[1] - view[0] <= MIN_WINDOW_S}
          >
            Narrower
          </button>
          <button type="button" className={BUTTON} onClick={() => act("wider")} disabled={!view}>
            Wider
          </button>
          <button type="button" className={BUTTON} onClick={() => setView(view ? null : opening)}>
            {view ? "Whole walk" : `First ${String(TILT_WINDOW_STRIDES)} strides`}
          </button>
          <p role="status" className="muted">
            {describeWindow(view, walk)}
          </p>
        </div>
      )}
    </>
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
  // Without a common clock a step's length is not known, its foot's stride is: one point per stride instead.
  const strides = splitUnknown(steps);
  const value = (s: Step) => (strides ? (s.stride_m ?? null) : s.length_m);
  const what = strides ? "stride" : "step";
  const traces: PlotData[] = (["left", "right"] as const).map((side) => {
    const mine = steps.filter((s) => s.side === side && !isExcluded(s.flags, excludedFlags));
    return {
      type: "scatter",
      mode: "markers",
      name: `${side} ${what}s`,
      x: mine.map((s) => s.heel_strike_s),
      y: mine.map(value),
      customdata: mine.map(() => side),
      text: mine.map((s) => describeFlags(s.flags, excludedFlags)),
      hovertemplate: `${side} ${what} at %{x:.2f} s: %{y:.3f} m<br>%{text}<extra></extra>`,
      marker: { size: 7, symbol: side === "left" ? "circle" : "square", color: SIDE_COLORS[side] },
    };
  });
  const flagged = steps.filter((s) => isExcluded(s.flags, excludedFlags));
  if (flagged.length > 0) {
    traces.push({
      type: "scatter",
      mode: "markers",
      name: `flagged ${what}s (not in the means)`,
      x: flagged.map((s) => s.heel_strike_s),
      y: flagged.map(value),
      customdata: flagged.map((s) => s.side),
      text: flagged.map((s) => describeFlags(s.flags, excludedFlags)),
      hovertemplate: `%{customdata} ${what} at %{x:.2f} s: %{y:.3f} m<br>%{text}<extra></extra>`,
      marker: { size: 10, symbol: "x-open", color: FLAG_COLOR },
    });
  }
  return traces;
}

export function StepLengthChart({
  steps,
  sensors,
  excludedFlags,
  freezing,
}: {
  steps: readonly Step[];
  /** the analysis's configuration: only 2 sensors measure each foot's stride without a common clock */
  sensors: number;
  excludedFlags?: ReadonlySet<string> | undefined;
  freezing?: Freezing | null | undefined;
}) {
  const data = useMemo(() => stepTraces(steps, excludedFlags), [steps, excludedFlags]);
  const layout = useMemo(() => freezingLayout(freezing), [freezing]);
  if (splitUnknown(steps)) {
    if (storedWithoutStrides(steps) && stridesMeasured(sensors)) {
      // an analysis stored before the step table kept each foot's stride: its per-step split is not drawn
      return (
        <p className="muted">
          {SESSION_FLAG_NOTES["unsynchronised"]} This analysis was stored without each foot&apos;s strides per step:
          analyse the recording again (comparison panel) to see them.
        </p>
      );
    }
    if (!stridesMeasured(sensors)) {
      // 3 or 4 sensors: the step lengths need the left/right split, and no stride per foot is measured
      return (
        <p className="muted">
          The shank sensors were recorded without a common clock: with {String(sensors)} sensors neither each
          step&apos;s length nor each foot&apos;s stride is known, so there is no step chart.
        </p>
      );
    }
    return (
      <ScatterChart
        name="steps"
        label={`Stride length per foot, left and right (${String(steps.length)} strides)`}
        description={`${SESSION_FLAG_NOTES["unsynchronised"] ?? ""} Each point is one foot's stride, ending at its heel strike: ● left, ■ right; a red ✕ is a flagged stride kept out of the means. Shaded bands are freezing-of-gait episodes.`}
        data={data}
        layout={layout}
        xTitle="heel strike time, each foot on its own sensor's clock (s)"
        yTitle="stride length (m)"
        height={320}
      />
    );
  }
  return (
    <ScatterChart
      name="steps"
      label={`Step length per step, left and right (${String(steps.length)} steps)`}
      description="● left, ■ right; a red ✕ is a flagged step kept out of the means (see the flags below). Shaded bands are freezing-of-gait episodes. The table of steps below lists every value."
      data={data}
      layout={layout}
      xTitle="heel strike time (s)"
      yTitle="step length (m)"
      height={320}
    />
  );
}
