import { render, screen, waitFor } from "@testing-library/react";
import type { PlotData } from "plotly.js-dist-min";
import { describe, expect, it, vi } from "vitest";
import type { AnalysisResult } from "../api/sessions";
import { nearestIndex, StepLengthChart, tiltAxis, tiltTraces, tiltWindow } from "./session-charts";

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
    const [left, right, flagged] = drawn[0] ?? [];
    expect(left?.x).toEqual([2]);
    expect(right?.x).toEqual([1.5]);
    expect(flagged?.x).toEqual([1]);
    expect(flagged?.customdata).toEqual(["left"]);
    // each trace has one marker style, so the legend tells left, right and flagged apart (issue 23 item 10)
    const styles = [left, right, flagged].map((t) => [t?.name, t?.marker?.symbol, t?.marker?.color]);
    expect(styles).toEqual([
      ["left steps", "circle", "#0b5cad"],
      ["right steps", "square", "#c24e00"],
      ["flagged steps (not in the means)", "x-open", "#b00020"],
    ]);
    expect(screen.getByRole("figure", { name: /Step length per step/ })).toBeInTheDocument();
  });

  it("warns that the left/right split is unknown when every step is unsynchronised, and only then", () => {
    const SIDES = ["right", "left"] as const;
    const step = (i: number, flags: string[]) => ({
      index: i,
      side: SIDES[i % 2] ?? "left",
      heel_strike_s: 6 + i * 0.6,
      length_m: i % 2 === 0 ? 0.95 : 0.28, // tripod-treadmill: the split of a 1.22 m stride lands at 0.95 / 0.28 m
      duration_s: 0.6,
      flags,
    });
    const { unmount } = render(<StepLengthChart steps={[0, 1, 2, 3].map((i) => step(i, ["unsynchronised"]))} />);
    expect(screen.getByText(/^The shank sensors did not share a clock: each left \+ right pair \(one stride\) is right/)).toBeInTheDocument();
    unmount();
    render(<StepLengthChart steps={[step(0, ["unsynchronised"]), step(1, [])]} />);
    expect(screen.queryByText(/did not share a clock/)).not.toBeInTheDocument();
  });

  it("opens a long walk's tilt chart on its first strides, with a range slider; a short one whole", () => {
    const time = Array.from({ length: 2001 }, (_, i) => i * 0.05); // 100 s at 20 Hz
    const strikes = (from: number) => Array.from({ length: 80 }, (_, i) => from + 1.2 * i);
    const walk = { ...traces, time_s: time, heel_strikes_s: { left: strikes(3), right: strikes(3.6) } };
    const window = tiltWindow(walk);
    // 1 s before the first heel strike to 1 s after the 5th of the later side: four strides of each leg
    expect(window?.[0]).toBeCloseTo(2, 6);
    expect(window?.[1]).toBeCloseTo(3.6 + 4 * 1.2 + 1, 6);
    expect(tiltAxis(window).xaxis).toEqual({ range: window, rangeslider: { visible: true, thickness: 0.12 } });
    expect(tiltWindow({ ...walk, heel_strikes_s: {} })).toEqual([0, 10]);
    expect(tiltWindow(traces)).toBeUndefined(); // 0.3 s: shown whole
    expect(tiltAxis(undefined)).toEqual({});
  });
});
