import { fireEvent, render, waitFor } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import { plotted, resetPlotly } from "@/testing/plotly-mock";
import { type AxisTitle, Chart, legendHeightPx, wrapLabel } from "./chart";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));

afterEach(resetPlotly);

// the patient page's trend series names (the walk of a new user: four conditions and configurations)
const SERIES = [
  "condition not recorded · straight walk · 4 sensors (shanks and thighs), default method",
  "medication OFF · free walk · 4 sensors (shanks and thighs), default method",
  "medication ON · straight walk · 2 sensors (shanks), default method",
  "treadmill, medication ON · straight walk · 2 sensors (shanks), default method",
];

/** A chart of one point per series of SERIES. */
function renderSeries(yTitle: AxisTitle) {
  render(
    <Chart
      label="Time frozen per visit"
      description="d"
      data={SERIES.map((name, i) => ({ name, x: [i], y: [i] }))}
      xTitle="visit date (date)"
      yTitle={yTitle}
    />,
  );
}

describe("wrapLabel", () => {
  it("keeps a short label on one line", () => {
    expect(wrapLabel("left shank", 30)).toEqual(["left shank"]);
  });

  it("breaks at · first, then at commas, then at spaces, each line within the width", () => {
    expect(wrapLabel(SERIES[0] ?? "", 80)).toEqual([
      "condition not recorded · straight walk",
      "4 sensors (shanks and thighs), default method",
    ]);
    expect(wrapLabel(SERIES[0] ?? "", 40)).toEqual([
      "condition not recorded · straight walk",
      "4 sensors (shanks and thighs),",
      "default method",
    ]);
    const narrow = wrapLabel(SERIES[0] ?? "", 20);
    for (const line of narrow) expect(line.length).toBeLessThanOrEqual(20);
    expect(narrow.join(" ").replace(/ · /g, " ")).toBe((SERIES[0] ?? "").replace(/ · /g, " ").replace(/·/g, ""));
  });

  it("leaves a word longer than the width whole", () => {
    expect(wrapLabel("supercalifragilistic walk", 10)).toEqual(["supercalifragilistic", "walk"]);
  });
});

describe("legendHeightPx", () => {
  it("packs short entries into one row, long ones one per row with their lines", () => {
    expect(legendHeightPx([["left"], ["right"], ["flagged"]], 500)).toBe(19);
    expect(legendHeightPx([["a".repeat(50), "b"], ["c".repeat(50)]], 500)).toBe(3 * 19);
  });
});

describe("Chart with long series names", () => {
  it("wraps the legend to the chart's width, grows by the extra legend rows and wraps a long y title", async () => {
    renderSeries("time frozen (freezing of gait) (% of the recording)");
    await waitFor(() => {
      expect(plotted).toHaveLength(1);
    });
    const { data, layout } = plotted[0] ?? { data: [], layout: {} };
    // jsdom lays nothing out: the chart assumes 640 px, i.e. legend lines of at most 76 characters
    const names = data.map((trace) => String(trace.name));
    expect(names[0]).toBe("condition not recorded · straight walk<br>4 sensors (shanks and thighs), default method");
    for (const name of names) for (const line of name.split("<br>")) expect(line.length).toBeLessThanOrEqual(76);
    expect(Number(layout.height)).toBeGreaterThan(320); // the plot keeps its height under a taller legend
    const yaxis = layout.yaxis as { title: { text: string } };
    expect(yaxis.title.text).toContain("<br>");
    expect(yaxis.title.text.replace("<br>", " ")).toBe("time frozen (freezing of gait) (% of the recording)");
  });

  it("leaves short names, the height and a short y title as they are", async () => {
    render(
      <Chart
        label="Tilt"
        description="d"
        data={[
          { name: "left shank", x: [0], y: [0] },
          { name: "right shank", x: [0], y: [0] },
        ]}
        xTitle="time (s)"
        yTitle="tilt (°)"
      />,
    );
    await waitFor(() => {
      expect(plotted).toHaveLength(1);
    });
    const { data, layout } = plotted[0] ?? { data: [], layout: {} };
    expect(data.map((t) => t.name)).toEqual(["left shank", "right shank"]);
    expect(layout.height).toBe(320);
    expect((layout.yaxis as { title: { text: string } }).title.text).toBe("tilt (°)");
  });
});

describe("Chart legend on a window resize", () => {
  let widthPx = 640;
  afterEach(() => {
    vi.restoreAllMocks();
  });
  const longestLine = (names: string[]) => Math.max(...names.flatMap((n) => n.split("<br>").map((l) => l.length)));

  it("wraps the legend again to the new width, and draws again only when the width changed", async () => {
    // jsdom lays nothing out: the plot's width is what the window would give it
    vi.spyOn(HTMLElement.prototype, "clientWidth", "get").mockImplementation(() => widthPx);
    widthPx = 1000;
    renderSeries("time frozen (%)");
    await waitFor(() => {
      expect(plotted).toHaveLength(1);
    });
    const wide = plotted[0];
    // 1000 px: lines of at most (1000 − 62) / 7.6 = 123 characters, every name on one line
    expect(wide?.data.map((t) => t.name)).toEqual(SERIES);

    fireEvent(window, new Event("resize")); // the same width: nothing to redo
    await new Promise((resolve) => setTimeout(resolve, 50));
    expect(plotted).toHaveLength(1);
    widthPx = 320;
    fireEvent(window, new Event("resize"));
    await waitFor(() => {
      expect(plotted).toHaveLength(2);
    });
    const narrow = plotted[1];
    const names = (narrow?.data ?? []).map((t) => String(t.name));
    expect(names).toHaveLength(SERIES.length);
    // 320 px: lines of at most (320 − 62) / 7.6 = 33 characters
    expect(longestLine(names)).toBeLessThanOrEqual(33);
    expect(names.every((n) => n.includes("<br>"))).toBe(true);
    expect(Number(narrow?.layout.height)).toBeGreaterThan(Number(wide?.layout.height)); // more legend rows
  });
});
