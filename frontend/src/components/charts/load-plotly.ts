import type PlotlyModule from "plotly.js-dist-min";

export type Plotly = typeof PlotlyModule;

let pending: Promise<Plotly> | null = null;

/**
 * plotly.js is large (~1.4 MB gzip): it is loaded on first use, in its own chunk,
 * so the main bundle stays small. Every chart shares the one import.
 */
export function loadPlotly(): Promise<Plotly> {
  pending ??= import("plotly.js-dist-min").then((mod) => mod.default);
  return pending;
}
