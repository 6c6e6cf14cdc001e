import { render, screen, waitFor } from "@testing-library/react";
import type { PlotData } from "plotly.js-dist-min";
import { afterEach, describe, expect, it, vi } from "vitest";
import { Chart } from "./chart";
import { plotlyLines, plotlySafeData, plotlyText } from "./plotly-text";

/** What the charts hand to Plotly.react (plotly.js itself does not run in jsdom). */
const drawn = vi.hoisted(() => ({ calls: [] as { data: Record<string, unknown>[]; layout: Record<string, unknown> }[] }));
vi.mock("./load-plotly", () => ({
  loadPlotly: () =>
    Promise.resolve({
      react: (_el: unknown, data: Record<string, unknown>[], layout: Record<string, unknown>) => {
        drawn.calls.push({ data, layout });
        return Promise.resolve({ on: () => undefined });
      },
      purge: () => undefined,
    }),
}));

afterEach(() => {
  drawn.calls.length = 0;
});

const LINK = '<a href="https://evil.example">open</a>';
const SHOWN = "&lt;a href=\"https://evil.example\"&gt;open&lt;/a&gt;";

describe("user text in charts is shown, not read as Plotly's HTML", () => {
  it("escapes &, < and >", () => {
    expect(plotlyText(`${LINK} & <b>`)).toBe(`${SHOWN} &amp; &lt;b&gt;`);
    expect(plotlyText("medication ON")).toBe("medication ON");
    expect(plotlyLines(`± 0.02<br>${LINK}`)).toBe(`± 0.02<br>${SHOWN}`); // hover texts keep their line breaks
  });

  it("escapes trace names, texts and hover texts, and keeps the numbers", () => {
    const [trace] = plotlySafeData([{ name: LINK, text: [LINK, "ok<br>unreliable"], x: [1, 2], y: [0.5, -0.25] }]);
    expect(trace?.name).toBe(SHOWN);
    expect(trace?.text).toEqual([SHOWN, "ok<br>unreliable"]);
    expect(trace?.y).toEqual([0.5, -0.25]);
    const withHover: Partial<PlotData> & { hovertext: string } = { hovertext: LINK };
    expect(plotlySafeData([withHover])[0]?.hovertext).toBe(SHOWN);
  });

  it("every chart draws the escaped traces; its text alternative keeps the text as written", async () => {
    render(
      <Chart label="Step length per visit" description="d" data={[{ name: LINK, x: [1], y: [0.6] }]} xTitle="visit (n)" yTitle="step length (m)" />,
    );
    await waitFor(() => {
      expect(drawn.calls).toHaveLength(1);
    });
    expect(drawn.calls[0]?.data[0]?.["name"]).toBe(SHOWN);
    expect(screen.getByText(new RegExp(`^${LINK.replace(/[.?*+^$()[\]\\/]/g, "\\$&")}: 1 point`))).toBeInTheDocument();
  });
});
