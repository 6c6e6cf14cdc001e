import { render, screen, waitFor } from "@testing-library/react";
import type { PlotData } from "plotly.js-dist-min";
import { describe, expect, it, vi } from "vitest";
import type { AnalysisResult } from "../api/sessions";
import { nearestIndex, StepLengthChart, tiltTraces } from "./session-charts";

const drawn: PlotData[][] = [];
vi.mock("@/components/charts/load-plotly", () => ({
  loadPlotly: () =>
    Promise.resolve({
      react: (el: HTMLElement, data: PlotData[]) => {
        drawn.push(data);
        return Promise.resolve(Object.assign(el, { on: () => undefined }));
      },
      purge: () => undefined,
    }),
}));

const traces: AnalysisResult["traces"] = {
  rate_hz: 10,
  time_s: [0, 0.1, 0.2, 0.3],
  segments: {
    right_shank: { tilt_deg: [1, 2, 3, 4], bias: {}, predicted: false },
    left_shank: { tilt_deg: [5, 6, 7, 8], bias: {}, predicted: false },
    left_thigh: { tilt_deg: [0, 0, 0, 0], bias: {}, predicted: true },
  },
  heel_strikes_s: { left: [0.11], right: [0.29, null] },
};

describe("session charts", () => {
  it("draws one tilt trace per segment plus heel strikes on each side's shank", () => {
    const data = tiltTraces(traces);
    expect(data.map((t) => t.name)).toEqual([
      "left thigh (predicted)",
      "left shank",
      "right shank",
      "left heel strikes",
      "right heel strikes",
    ]);
    expect(data[0]?.line?.dash).toBe("dash");
    expect(data[3]?.y).toEqual([6]);
    expect(data[4]?.y).toEqual([4]);
    expect(nearestIndex([0, 1, 2], 1.4)).toBe(1);
  });

  it("marks flagged steps with a distinct marker and one point per step per side", async () => {
    drawn.length = 0;
    render(
      <StepLengthChart
        steps={[
          { index: 0, side: "left", heel_strike_s: 1, length_m: 0.5, duration_s: null, flags: ["bout_start"] },
          { index: 1, side: "right", heel_strike_s: 1.5, length_m: 0.6, duration_s: 0.5, flags: [] },
          { index: 2, side: "left", heel_strike_s: 2, length_m: 0.62, duration_s: 0.5, flags: ["weak_anchor"] },
        ]}
      />,
    );
    await waitFor(() => expect(drawn).toHaveLength(1));
    const [left, right] = drawn[0] ?? [];
    expect(left?.x).toEqual([1, 2]);
    expect(right?.x).toEqual([1.5]);
    expect(left?.marker?.symbol).toEqual(["x-open", "circle"]);
    expect(screen.getByRole("figure", { name: /Step length per step/ })).toBeInTheDocument();
  });
});
