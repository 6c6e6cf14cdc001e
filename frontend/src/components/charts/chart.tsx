import type { Config, Datum, Layout, PlotData, PlotlyHTMLElement } from "plotly.js-dist-min";
import { useEffect, useRef, useState } from "react";
import { loadPlotly } from "./load-plotly";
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
  /** Text alternative: what the chart shows, for screen readers (and printed under it). */
  description?: string;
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
  /** Stable hook for tests (`data-chart`). */
  name?: string;
}

const CONFIG: Config = {
  responsive: true,
  displaylogo: false,
  modeBarButtonsToRemove: ["select2d", "lasso2d", "toImage"],
};

/**
 * Shared Plotly wrapper. Loads plotly.js lazily, draws with `Plotly.react`, reports the draw time in
 * `data-render-ms` and sets `data-ready="true"` once drawn (the e2e run reads both).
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
  name,
}: ChartProps) {
  const plotRef = useRef<HTMLDivElement>(null);
  const clickRef = useRef(onPointClick);
  const listening = useRef(false);
  const [state, setState] = useState<"loading" | "ready" | "error">("loading");

  useEffect(() => {
    clickRef.current = onPointClick;
  }, [onPointClick]);

  useEffect(() => {
    const el = plotRef.current;
    if (!el) return;
    const run = { cancelled: false };
    const stale = () => run.cancelled;
    const fullLayout: Layout = {
      height,
      margin: { l: 64, r: y2Title ? 64 : 16, t: 16, b: 56 },
      hovermode: "closest",
      legend: { orientation: "h", y: height < 300 ? -0.45 : -0.25 },
      font: { family: "system-ui, sans-serif", size: 13, color: "#1b1f24" },
      paper_bgcolor: "#ffffff",
      plot_bgcolor: "#ffffff",
      ...layout,
      xaxis: { title: { text: xTitle }, type: xType, automargin: true, zeroline: false, ...layout?.xaxis },
      yaxis: { title: { text: yTitle }, automargin: true, zeroline: false, ...layout?.yaxis },
      ...(y2Title
        ? { yaxis2: { title: { text: y2Title }, overlaying: "y", side: "right", automargin: true } }
        : {}),
    };
    const started = performance.now();
    loadPlotly()
      .then(async (Plotly) => {
        if (stale()) return;
        const graph: PlotlyHTMLElement = await Plotly.react(el, data, fullLayout, CONFIG);
        if (stale()) return;
        el.dataset["renderMs"] = (performance.now() - started).toFixed(0);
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
  }, [data, layout, xTitle, yTitle, y2Title, xType, height]);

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

  const captionId = `${name ?? "chart"}-caption`;
  return (
    <figure className="chart" aria-labelledby={captionId}>
      <figcaption id={captionId} className="chart__caption">
        {label}
      </figcaption>
      {description && <p className="chart__description">{description}</p>}
      <div
        ref={plotRef}
        className="chart__plot"
        style={{ minBlockSize: `${String(height)}px` }}
        data-chart={name}
        data-ready={state === "ready" ? "true" : "false"}
        aria-hidden="true"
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
