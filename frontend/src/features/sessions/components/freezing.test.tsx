import { render, screen, waitFor } from "@testing-library/react";
import { describe, expect, it, vi } from "vitest";
import { plotted, resetPlotly } from "@/testing/plotly-mock";
import { type Freezing, FreezingSummary, freezingLayout, freezingShapes } from "./freezing";
import { StepLengthChart, TiltChart } from "./session-charts";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));

const freezing: Freezing = {
  model_version: "fog-lr1-test",
  percent_time_frozen: 12.34,
  n_episodes: 2,
  mean_duration_s: 2.5,
  longest_duration_s: 3.0,
  total_duration_s: 5.0,
  n_steps_freezing: 4,
  episodes: [
    { start_s: 4.0, end_s: 6.0, duration_s: 2.0 },
    { start_s: 10.5, end_s: 13.5, duration_s: 3.0 },
  ],
};

describe("freezing of gait", () => {
  it("shades one band per episode over the chart's full height, behind the data", () => {
    const shapes = freezingShapes(freezing);
    expect(shapes.map((s) => [s.x0, s.x1, s.y0, s.y1, s.yref, s.layer])).toEqual([
      [4.0, 6.0, 0, 1, "paper", "below"],
      [10.5, 13.5, 0, 1, "paper", "below"],
    ]);
    expect(freezingLayout(freezing).shapes).toHaveLength(2);
    expect(freezingLayout({ ...freezing, n_episodes: 0, episodes: [] }).shapes).toEqual([]);
    expect(freezingLayout(null).shapes).toEqual([]);
  });

  it("draws the bands on the tilt and the step charts", async () => {
    resetPlotly();
    const traces = { rate_hz: 10, time_s: [0, 0.1], segments: {}, heel_strikes_s: {} };
    render(<TiltChart traces={traces} freezing={freezing} />);
    render(
      <StepLengthChart
        steps={[{ index: 0, side: "left", heel_strike_s: 5, length_m: 0.1, duration_s: 0.5, flags: ["freezing"] }]}
        sensors={4}
        freezing={freezing}
      />,
    );
    await waitFor(() => expect(plotted).toHaveLength(2));
    expect(plotted.map((p) => p.layout.shapes?.length)).toEqual([2, 2]);
  });

  it("states the time frozen, the episodes and their durations", () => {
    render(<FreezingSummary freezing={freezing} />);
    const cards = screen.getByRole("list", { name: "Freezing of gait" });
    expect(cards).toHaveTextContent("Time frozen12.3 %");
    expect(cards).toHaveTextContent("Episodes2");
    expect(cards).toHaveTextContent("Longest episode3.0 s");
    const episodes = screen.getByRole("list", { name: "Freezing episodes" });
    expect(episodes).toHaveTextContent("4.0–6.0 s (2.0 s)");
    expect(episodes).toHaveTextContent("10.5–13.5 s (3.0 s)");
  });

  it("says so when there is no episode or no detector", () => {
    const { rerender } = render(<FreezingSummary freezing={{ ...freezing, n_episodes: 0, episodes: [] }} />);
    expect(screen.getByText(/No freezing of gait detected/)).toBeInTheDocument();
    rerender(<FreezingSummary freezing={null} />);
    expect(screen.getByText(/without the freezing-of-gait detector/)).toBeInTheDocument();
  });
});
