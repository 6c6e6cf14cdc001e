import type { Config, Datum, Layout, PlotData, PlotlyHTMLElement } from "plotly.js-dist-min";
import { useEffect, useId, useMemo, useRef, useState } from "react";
import { loadPlotly } from "./load-plotly";
import { plotlySafeData, plotlyText } from "./plotly-text";
import "./chart.css";

/** An axis title must carry its unit in parentheses, e.g. "time (s)" or "tilt (°)". */
export type AxisTitle = `${string} (${string})`;

export interface ChartPoint {
  curveNumber: number;
  pointNumber: number;
  customdata: Datum | undefined;
}

export interface ChartProps {
  /** Accessible name of the chart (also its visible caption). */
  label: string;
  /**
   * How to read the chart, shown under the caption. Together with a summary of each trace (points and range,
   * built here from the data), it is the chart's text alternative (`aria-describedby`).
   */
  description: string;
  data: PlotData[];
  xTitle: AxisTitle;
  yTitle: AxisTitle;
  /** Title of a secondary y axis (traces with `yaxis: "y2"`). */
  y2Title?: AxisTitle;
  xType?: "linear" | "date";
  /** Extra layout (shapes such as the MCID band, legend position…). */
  layout?: Partial<Layout>;
  height?: number;
  onPointClick?: (point: ChartPoint) => void;
  /** Called with the x-axis range [start, end] after the user zooms, pans or drags a range slider (null: autorange). */
  onXRangeChange?: (range: [number, number] | null) => void;
  /** Stable hook for tests (`data-chart`). */
  name?: string;
}

function compact(v: number): string {
  return Math.abs(v) >= 100 ? v.toFixed(0) : v.toPrecision(3);
}

/** "left steps: 12 points, step length 0.612 to 0.771 m; …" — what a screen reader gets instead of the plot. */
export function summarizeTraces(data: readonly Partial<PlotData>[], yTitle: AxisTitle): string {
  const [, quantity = yTitle, unit = ""] = /^(.*) \((.*)\)$/.exec(yTitle) ?? [];
  const parts = data.map((trace, i) => {
    const ys = ((trace.y ?? []) as unknown[]).filter((v): v is number => typeof v === "number" && Number.isFinite(v));
    const name = trace.name ?? `series ${String(i + 1)}`;
    const n = (trace.x ?? trace.y ?? []).length;
    if (ys.length === 0) return `${name}: ${String(n)} point${n === 1 ? "" : "s"}, no values`;
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of ys) {
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    const range = lo === hi ? compact(lo) : `${compact(lo)} to ${compact(hi)}`;
    return `${name}: ${String(n)} point${n === 1 ? "" : "s"}, ${quantity} ${range} ${unit}`.trimEnd();
  });
  return `${parts.join("; ")}.`;
}

/** Average width of a character of the charts' 13-px font, and the height of one legend line (px). */
const CHAR_PX = 7.6;
const LEGEND_LINE_PX = 19;
/** A legend entry's symbol and gaps, besides its text (px). */
const LEGEND_SYMBOL_PX = 46;

/**
 * Breaks a label into lines of at most `maxChars` characters: at " · " if that is enough, else also at ", ",
 * else also at spaces (a longer word stays whole); a line does not end in a "·". Plotly wraps neither legend
 * entries nor axis titles, so an unwrapped long label runs past the chart's edge or is cut off.
 */
export function wrapLabel(text: string, maxChars: number): string[] {
  if (text.length <= maxChars) return [text];
  const levels = [/(?<= · )/, /(?<= · |, )/, /(?<= · |, | )/];
  let lines: string[] = [];
  for (const level of levels) {
    lines = [];
    let line = "";
    // each separator stays with the piece before it
    for (const piece of text.split(level)) {
      if (line !== "" && (line + piece).trimEnd().length > maxChars) {
        lines.push(line);
        line = piece;
      } else {
        line += piece;
      }
    }
    lines.push(line);
    lines = lines.map((l) => l.replace(/ ·\s*$/, "").trimEnd()).filter((l) => l !== "");
    if (lines.every((l) => l.length <= maxChars)) break;
  }
  return lines;
}

/** Height of a horizontal legend of these entries (lines each) packed into rows `widthPx` wide. */
export function legendHeightPx(entries: readonly string[][], widthPx: number): number {
  let height = 0;
  let rowWidth = 0;
  let rowLines = 0;
  for (const lines of entries) {
    const w = LEGEND_SYMBOL_PX + CHAR_PX * Math.max(...lines.map((l) => l.length));
    if (rowWidth > 0 && rowWidth + w > widthPx) {
      height += rowLines * LEGEND_LINE_PX;
      rowWidth = 0;
      rowLines = 0;
    }
    rowWidth += w;
    rowLines = Math.max(rowLines, lines.length);
  }
  return height + rowLines * LEGEND_LINE_PX;
}

/** The x range a `plotly_relayout` event set, null for "autorange", undefined if it did not touch the x axis. */
export function relayoutXRange(event: Record<string, unknown>): [number, number] | null | undefined {
  if (event["xaxis.autorange"] === true) return null;
  const pair = event["xaxis.range"];
  const [a, b] = Array.isArray(pair) ? (pair as unknown[]) : [event["xaxis.range[0]"], event["xaxis.range[1]"]];
  const lo = typeof a === "string" ? Number(a) : a;
  const hi = typeof b === "string" ? Number(b) : b;
  if (typeof lo === "number" && typeof hi === "number" && Number.isFinite(lo) && Number.isFinite(hi)) return [lo, hi];
  return undefined;
}

/**
 * Plotly draws into the div: its first SVG (axes, traces, legend) becomes one image named `label` and described
 * by `describedBy`; the other SVG layers (hover labels…) are hidden. The mode bar's buttons stay reachable.
 */
function labelPlot(el: HTMLElement, label: string, describedBy: string): void {
  el.querySelectorAll("svg.main-svg").forEach((svg, i) => {
    if (i === 0) {
      svg.setAttribute("role", "img");
      svg.setAttribute("aria-label", label);
      svg.setAttribute("aria-describedby", describedBy);
    } else {
      svg.setAttribute("aria-hidden", "true");
    }
  });
}

const CONFIG: Config = {
  responsive: true,
  displaylogo: false,
  // sendChartToCloud ("Share chart...") would upload the chart, i.e. patient data, to Plotly Cloud.
  modeBarButtonsToRemove: ["select2d", "lasso2d", "toImage", "sendChartToCloud"],
};

/** How long the plot's width must stay put before the chart draws again (a window drag sends many resizes). */
export const RESIZE_DEBOUNCE_MS = 150;

const uirevisions = new WeakMap<object, number>();
let lastUirevision = 0;

/**
 * Plotly's `uirevision` for these data: the same while the data are the same object, so a redraw for a new width
 * keeps the user's zoom, pan and hidden legend entries; new data start from the figure as given.
 */
function uirevisionOf(data: object): number {
  let revision = uirevisions.get(data);
  if (revision === undefined) {
    lastUirevision += 1;
    revision = lastUirevision;
    uirevisions.set(data, revision);
  }
  return revision;
}

/**
 * Shared Plotly wrapper. Loads plotly.js lazily, draws with `Plotly.react`, reports the draw time in
 * `data-render-ms` and sets `data-ready="true"` once drawn (the e2e run reads both). When its box settles at
 * another width it draws again (legend and y title wrapped anew), keeping the user's zoom, pan and hidden legend
 * entries (`uirevision`).
 */
export function Chart({
  label,
  description,
  data,
  xTitle,
  yTitle,
  y2Title,
  xType = "linear",
  layout,
  height = 320,
  onPointClick,
  onXRangeChange,
  name,
}: ChartProps) {
  const plotRef = useRef<HTMLDivElement>(null);
  const clickRef = useRef(onPointClick);
  const rangeRef = useRef(onXRangeChange);
  const listening = useRef(false);
  const [state, setState] = useState<"loading" | "ready" | "error">("loading");
  const uid = useId();
  const captionId = `${uid}-caption`;
  const descriptionId = `${uid}-description`;
  const summaryId = `${uid}-summary`;
  const describedBy = `${descriptionId} ${summaryId}`;
  const a11y = useRef({ label, describedBy });
  // the width the legend and the y title were last wrapped to; a resize to another width draws again
  const drawnWidth = useRef(0);
  const [resized, setResized] = useState(0);

  useEffect(() => {
    clickRef.current = onPointClick;
    rangeRef.current = onXRangeChange;
  }, [onPointClick, onXRangeChange]);

  useEffect(() => {
    const el = plotRef.current;
    if (!el) return;
    let timer: ReturnType<typeof setTimeout> | undefined;
    const onResize = () => {
      clearTimeout(timer);
      timer = setTimeout(() => {
        const width = el.clientWidth;
        if (width > 0 && width !== drawnWidth.current) setResized((n) => n + 1);
      }, RESIZE_DEBOUNCE_MS);
    };
    // The plot's own box: it also changes when only its container does (a sidebar); the window is the fallback.
    if (typeof ResizeObserver === "function") {
      const observer = new ResizeObserver(onResize);
      observer.observe(el);
      return () => {
        observer.disconnect();
        clearTimeout(timer);
      };
    }
    window.addEventListener("resize", onResize);
    return () => {
      window.removeEventListener("resize", onResize);
      clearTimeout(timer);
    };
  }, []);

  useEffect(() => {
    const el = plotRef.current;
    if (!el) return;
    const run = { cancelled: false };
    const stale = () => run.cancelled;
    // On touch screens the mode bar's buttons are finger-sized (chart.css): leave them room above the plot.
    const coarse = typeof window.matchMedia === "function" && window.matchMedia("(pointer: coarse)").matches;
    // Long series names are wrapped to the chart's width and the chart grows by the legend's extra rows, so
    // the plot keeps its height; a y title longer than the plot is wrapped too.
    const widthPx = el.clientWidth > 0 ? el.clientWidth : 640;
    drawnWidth.current = widthPx;
    const legendChars = Math.max(20, Math.floor((widthPx - LEGEND_SYMBOL_PX - 16) / CHAR_PX));
    const safeData = plotlySafeData(data).map((trace) =>
      typeof trace.name === "string" ? { ...trace, name: wrapLabel(trace.name, legendChars).join("<br>") } : trace,
    );
    const entries = safeData.flatMap((trace) =>
      trace.showlegend !== false && typeof trace.name === "string" && trace.name !== "" ? [trace.name.split("<br>")] : [],
    );
    const showsLegend = layout?.showlegend !== false && (entries.length > 1 || layout?.showlegend === true);
    const extraPx = showsLegend ? Math.max(0, legendHeightPx(entries, widthPx - 80) - LEGEND_LINE_PX) : 0;
    const plotPx = height - 72 - (showsLegend ? LEGEND_LINE_PX : 0);
    const yText = wrapLabel(yTitle, Math.max(16, Math.floor(plotPx / CHAR_PX)))
      .map(plotlyText)
      .join("<br>");
    // uirevision is Plotly's, missing from @types/plotly.js
    const fullLayout: Layout & { uirevision: number } = {
      uirevision: uirevisionOf(data),
      height: height + extraPx,
      margin: { l: 64, r: y2Title ? 64 : 16, t: coarse ? 52 : 16, b: 56 },
      hovermode: "closest",
      // Above the plot: below it the legend covered the x-axis title (its height varies with the entries).
      legend: { orientation: "h", x: 0, xanchor: "left", y: 1.02, yanchor: "bottom" },
      font: { family: "system-ui, sans-serif", size: 13, color: "#1b1f24" },
      paper_bgcolor: "#ffffff",
      plot_bgcolor: "#ffffff",
      ...layout,
      xaxis: { title: { text: plotlyText(xTitle) }, type: xType, automargin: true, zeroline: false, ...layout?.xaxis },
      yaxis: { title: { text: yText }, automargin: true, zeroline: false, ...layout?.yaxis },
      ...(y2Title
        ? { yaxis2: { title: { text: plotlyText(y2Title) }, overlaying: "y", side: "right", automargin: true } }
        : {}),
    };
    const started = performance.now();
    loadPlotly()
      .then(async (Plotly) => {
        if (stale()) return;
        // User text (a visit's condition in a series name …) is shown, never read as Plotly's HTML subset.
        const graph: PlotlyHTMLElement = await Plotly.react(el, safeData, fullLayout, CONFIG);
        if (stale()) return;
        el.dataset["renderMs"] = (performance.now() - started).toFixed(0);
        labelPlot(el, a11y.current.label, a11y.current.describedBy);
        if (!listening.current) {
          listening.current = true;
          graph.on("plotly_click", (event) => {
            const point = event.points[0];
            if (point && clickRef.current) {
              clickRef.current({
                curveNumber: point.curveNumber,
                pointNumber: point.pointNumber,
                customdata: point.customdata,
              });
            }
          });
          graph.on("plotly_relayout", (event) => {
            const range = relayoutXRange(event);
            if (range !== undefined) rangeRef.current?.(range);
          });
        }
        setState("ready");
      })
      .catch((err: unknown) => {
        if (stale()) return;
        console.warn("chart could not be drawn", err);
        setState("error");
      });
    return () => {
      run.cancelled = true;
    };
  }, [data, layout, xTitle, yTitle, y2Title, xType, height, resized]);

  useEffect(() => {
    a11y.current = { label, describedBy };
    if (state === "ready" && plotRef.current) labelPlot(plotRef.current, label, describedBy);
  }, [state, label, describedBy]);

  useEffect(() => {
    const el = plotRef.current;
    return () => {
      if (el && listening.current) {
        void loadPlotly().then((Plotly) => {
          Plotly.purge(el);
        });
      }
    };
  }, []);

  const summary = useMemo(() => summarizeTraces(data, yTitle), [data, yTitle]);
  return (
    <figure className="chart" aria-labelledby={captionId}>
      <figcaption id={captionId} className="chart__caption">
        {label}
      </figcaption>
      <p id={descriptionId} className="chart__description">
        {description}
      </p>
      <p id={summaryId} className="visually-hidden">
        {summary}
      </p>
      {/* Plotly's drawing is one image to assistive technology (see labelPlot): named like the caption,
          described by the text above and the per-trace summary. */}
      <div
        ref={plotRef}
        className="chart__plot"
        style={{ minBlockSize: `${String(height)}px` }}
        data-chart={name}
        data-ready={state === "ready" ? "true" : "false"}
      />
      {state === "loading" && (
        <p className="chart__status" role="status">
          Drawing the chart…
        </p>
      )}
      {state === "error" && (
        <p className="chart__status chart__status--error" role="alert">
          The chart could not be drawn.
        </p>
      )}
    </figure>
  );
}
