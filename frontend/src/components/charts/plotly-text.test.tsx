import { render, screen, waitFor } from "@testing-library/react";
import type { PlotData } from "plotly.js-dist-min";
import { afterEach, describe, expect, it, vi } from "vitest";
import type { MetricTrend } from "@/lib/trends";
import { plotted, resetPlotly } from "@/testing/plotly-mock";
import { trendPoint } from "@/testing/trends";
import { Chart } from "./chart";
import { plotlyLines, plotlySafeData, plotlyText } from "./plotly-text";
import { trendTraces } from "./trend-traces";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));

afterEach(resetPlotly);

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
      expect(plotted).toHaveLength(1);
    });
    expect(plotted[0]?.data[0]?.name).toBe(SHOWN);
    expect(screen.getByText(new RegExp(`^${LINK.replace(/[.?*+^$()[\]\\/]/g, "\\$&")}: 1 point`))).toBeInTheDocument();
  });

  it("the trend charts of the patient page and the report: a condition with a link is shown as text", async () => {
    const trend: MetricTrend = {
      metric: "step_length_m",
      label: "Step length",
      unit: "m",
      mcid: [],
      series: [
        {
          key: `4 sensors · best · ${LINK} · straight_walk`,
          label: `${LINK} · straight walk`,
          condition: LINK,
          test: "straight_walk",
          config: { sensors: 4, thigh: null, method: "best" },
          points: [trendPoint(1, 0.6)],
        },
      ],
    };
    const traces = trendTraces(trend, new Map([["v1", "2026-03-01T10:00:00Z"]]), new Map());
    render(<Chart label="Step length" description="d" data={traces} xTitle="visit date (date)" yTitle="step length (m)" />);
    await waitFor(() => {
      expect(plotted).toHaveLength(1);
    });
    const [trace] = plotted[0]?.data ?? [];
    expect(trace?.name).toBe(`${SHOWN} · straight walk`);
    // the hover label shows the (escaped) name through %{fullData.name}: no user text in the template's markup
    expect(String(trace?.hovertemplate)).not.toContain("evil.example");
  });
});
