import { render, waitFor } from "@testing-library/react";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { plotlyHandler, plotted } from "@/testing/plotly-mock";
import { Chart, RESIZE_DEBOUNCE_MS } from "./chart";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));

/** A ResizeObserver the test fires by hand (jsdom has none and lays nothing out). */
class FakeResizeObserver {
  static last: FakeResizeObserver | undefined;
  readonly observed: Element[] = [];
  private readonly callback: ResizeObserverCallback;
  constructor(callback: ResizeObserverCallback) {
    this.callback = callback;
    FakeResizeObserver.last = this;
  }
  observe(el: Element) {
    this.observed.push(el);
  }
  unobserve(el: Element) {
    this.observed.splice(this.observed.indexOf(el), 1);
  }
  disconnect() {
    this.observed.length = 0;
  }
  fire() {
    this.callback([], this);
  }
}

/** The `uirevision` of the i-th Plotly.react call (@types/plotly.js's Layout lacks the attribute). */
const uirevision = (i: number): unknown => (plotted[i]?.layout as { uirevision?: unknown } | undefined)?.uirevision;

const sleep = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

describe("Chart on a resize of its box", () => {
  let widthPx = 1000;
  beforeEach(() => {
    vi.stubGlobal("ResizeObserver", FakeResizeObserver);
    vi.spyOn(HTMLElement.prototype, "clientWidth", "get").mockImplementation(() => widthPx);
  });
  afterEach(() => {
    vi.unstubAllGlobals();
    vi.restoreAllMocks();
  });

  it("follows a container resize once it settles, and keeps the user's zoom and hidden legend entries", async () => {
    widthPx = 1000;
    const data = [
      { name: "left steps", x: [0, 1], y: [0.6, 0.62] },
      { name: "right steps", x: [0.5, 1.5], y: [0.61, 0.63] },
    ];
    const onXRangeChange = vi.fn();
    const { rerender } = render(
      <Chart label="Steps" description="d" data={data} xTitle="time (s)" yTitle="step length (m)" onXRangeChange={onXRangeChange} />,
    );
    await waitFor(() => {
      expect(plotted).toHaveLength(1);
    });
    const first = plotted[0];
    const observer = FakeResizeObserver.last;
    expect(observer?.observed).toEqual([first?.el]); // the plot's own box, not the window
    expect(uirevision(0)).toBeDefined();
    // the user zooms (Plotly keeps it, and legend toggles, across Plotly.react while uirevision stays the same)
    plotlyHandler(first?.el, "plotly_relayout")?.({ "xaxis.range[0]": 0.2, "xaxis.range[1]": 0.8 });
    expect(onXRangeChange).toHaveBeenCalledWith([0.2, 0.8]);

    // a sidebar opens: the box narrows over a few frames, the window does not change
    widthPx = 700;
    observer?.fire();
    await sleep(RESIZE_DEBOUNCE_MS / 3);
    widthPx = 400;
    observer?.fire();
    observer?.fire();
    expect(plotted).toHaveLength(1); // not while it still moves
    await waitFor(() => {
      expect(plotted).toHaveLength(2);
    });
    await sleep(2 * RESIZE_DEBOUNCE_MS);
    expect(plotted).toHaveLength(2); // one redraw for the whole resize
    expect(uirevision(1)).toBe(uirevision(0));

    observer?.fire(); // the same width again: nothing to redo
    await sleep(2 * RESIZE_DEBOUNCE_MS);
    expect(plotted).toHaveLength(2);

    // new data: the figure as given, not the old zoom
    rerender(
      <Chart label="Steps" description="d" data={[...data]} xTitle="time (s)" yTitle="step length (m)" onXRangeChange={onXRangeChange} />,
    );
    await waitFor(() => {
      expect(plotted).toHaveLength(3);
    });
    expect(uirevision(2)).not.toBe(uirevision(0));
  });
});

describe("the Plotly stand-in", () => {
  it("keeps each chart's handlers apart", async () => {
    const first = vi.fn();
    const second = vi.fn();
    const chart = (name: string, onXRangeChange: (range: [number, number] | null) => void) => (
      <Chart label={name} description="d" data={[{ x: [0], y: [0] }]} xTitle="time (s)" yTitle="tilt (°)" onXRangeChange={onXRangeChange} />
    );
    render(
      <>
        {chart("first", first)}
        {chart("second", second)}
      </>,
    );
    await waitFor(() => {
      expect(plotted).toHaveLength(2);
    });
    plotlyHandler(plotted[0]?.el, "plotly_relayout")?.({ "xaxis.range": [1, 2] });
    expect(first).toHaveBeenCalledWith([1, 2]);
    expect(second).not.toHaveBeenCalled();
  });
});
