import type { Layout, PlotData } from "plotly.js-dist-min";

/**
 * A stand-in for `@/components/charts/load-plotly` (plotly.js itself does not run in jsdom): it records what
 * the charts hand to `Plotly.react` and the event handlers they attach. In a test file:
 *
 *     vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));
 *     afterEach(resetPlotly);
 *
 * then read `plotted` (one entry per `Plotly.react` call, in order) and `plotlyHandlers`.
 */
export interface PlotlyCall {
  el: HTMLElement;
  data: PlotData[];
  layout: Partial<Layout>;
}

export const plotted: PlotlyCall[] = [];

/** The last handler each event (`plotly_relayout`, …) was given, across every chart. */
export const plotlyHandlers = new Map<string, (event: Record<string, unknown>) => void>();

export function resetPlotly(): void {
  plotted.length = 0;
  plotlyHandlers.clear();
}

export function loadPlotly() {
  return Promise.resolve({
    react: (el: HTMLElement, data: PlotData[], layout: Partial<Layout>) => {
      plotted.push({ el, data, layout });
      const on = (event: string, handler: (e: Record<string, unknown>) => void) => {
        plotlyHandlers.set(event, handler);
      };
      return Promise.resolve(Object.assign(el, { on }));
    },
    purge: () => undefined,
  });
}
