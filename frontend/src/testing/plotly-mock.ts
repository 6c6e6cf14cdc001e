import type { Layout, PlotData } from "plotly.js-dist-min";

/**
 * A stand-in for `@/components/charts/load-plotly` (plotly.js itself does not run in jsdom): it records what
 * the charts hand to `Plotly.react` and the event handlers each chart attaches. In a test file:
 *
 *     vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));
 *
 * then read `plotted` (one entry per `Plotly.react` call, in order) and `plotlyHandler(el, event)` (`el`: the
 * chart's `plotted[i].el`). The test setup (src/testing/setup.ts) calls `resetPlotly` after every test.
 */
export interface PlotlyCall {
  el: HTMLElement;
  data: PlotData[];
  layout: Partial<Layout>;
}

type Handler = (event: Record<string, unknown>) => void;

export const plotted: PlotlyCall[] = [];

const handlers = new Map<HTMLElement, Map<string, Handler>>();

/** The handler the chart drawn into `el` gave `event` (`plotly_relayout`, …), if any. */
export function plotlyHandler(el: HTMLElement | undefined, event: string): Handler | undefined {
  return el ? handlers.get(el)?.get(event) : undefined;
}

export function resetPlotly(): void {
  plotted.length = 0;
  handlers.clear();
}

export function loadPlotly() {
  return Promise.resolve({
    react: (el: HTMLElement, data: PlotData[], layout: Partial<Layout>) => {
      plotted.push({ el, data, layout });
      const on = (event: string, handler: Handler) => {
        const own = handlers.get(el) ?? new Map<string, Handler>();
        own.set(event, handler);
        handlers.set(el, own);
      };
      return Promise.resolve(Object.assign(el, { on }));
    },
    purge: () => undefined,
  });
}
