import { render, screen, waitFor } from "@testing-library/react";
import { describe, expect, it, vi } from "vitest";
import type { AnalysisResult, Step } from "../api/sessions";
import userEvent from "@testing-library/user-event";
import {
  describeWindow,
  moveWindow,
  nearestIndex,
  StepLengthChart,
  TiltChart,
  tiltAxis,
  tiltTraces,
  tiltWindow,
} from "./session-charts";
import { plotlyHandler, plotted, resetPlotly } from "@/testing/plotly-mock";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));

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
    resetPlotly();
    render(
      <StepLengthChart
        steps={[
          { index: 0, side: "left", heel_strike_s: 1, length_m: 0.5, duration_s: null, flags: ["bout_start"] },
          { index: 1, side: "right", heel_strike_s: 1.5, length_m: 0.6, duration_s: 0.5, flags: [] },
          { index: 2, side: "left", heel_strike_s: 2, length_m: 0.62, duration_s: 0.5, flags: ["weak_anchor"] },
        ]}
        sensors={2}
      />,
    );
    await waitFor(() => expect(plotted).toHaveLength(1));
    const [left, right, flagged] = plotted[0]?.data ?? [];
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

  it("without a common clock plots each foot's strides, not the unknown step split, and says why", async () => {
    resetPlotly();
    const u = ["unsynchronised"];
    render(
      <StepLengthChart
        steps={[
          { index: 0, side: "right", heel_strike_s: 1, length_m: null, duration_s: null, stride_m: 0.41, flags: [...u, "bout_start"] },
          { index: 1, side: "left", heel_strike_s: 1.3, length_m: null, duration_s: null, stride_m: 1.21, flags: u },
          { index: 2, side: "right", heel_strike_s: 2.2, length_m: null, duration_s: null, stride_m: 1.25, flags: u },
        ]}
        sensors={2}
        excludedFlags={new Set(["bout_start", "turning"])} // 2 sensors: unsynchronised is in the means
      />,
    );
    await waitFor(() => expect(plotted).toHaveLength(1));
    const [left, right, flagged] = plotted[0]?.data ?? [];
    expect([left?.name, right?.name, flagged?.name]).toEqual([
      "left strides",
      "right strides",
      "flagged strides (not in the means)",
    ]);
    expect(left?.y).toEqual([1.21]);
    expect(right?.y).toEqual([1.25]);
    expect(flagged?.y).toEqual([0.41]);
    expect(screen.getByRole("figure", { name: /Stride length per foot/ })).toBeInTheDocument();
    expect(screen.getByText(/recorded without a common clock/)).toBeInTheDocument();
  });

  it("without a common clock, 2 sensors stored before the strides were kept: analyse again", () => {
    resetPlotly();
    const u = ["unsynchronised"];
    render(
      <StepLengthChart
        steps={[
          { index: 0, side: "right", heel_strike_s: 1, length_m: 0.55, duration_s: 0.6, stride_m: null, flags: u },
          { index: 1, side: "left", heel_strike_s: 1.6, length_m: 0.6, duration_s: 0.6, stride_m: null, flags: u },
        ]}
        sensors={2}
      />,
    );
    expect(screen.getByText(/stored without each foot's strides per step: analyse the recording again/)).toBeInTheDocument();
    expect(plotted).toHaveLength(0);
  });

  it.each([
    [4, null],
    [3, null],
    [4, { length_m: 0.55, duration_s: 0.6 }], // stored before: analysing again gives no strides either
  ])("without a common clock, %i sensors: no step chart and no advice to analyse again", (sensors, stored) => {
    resetPlotly();
    const u = ["unsynchronised"];
    const step = (index: number): Step => ({
      index,
      side: index % 2 === 0 ? "right" : "left",
      heel_strike_s: 1 + 0.6 * index,
      length_m: stored?.length_m ?? null,
      duration_s: stored?.duration_s ?? null,
      stride_m: null,
      flags: u,
    });
    render(<StepLengthChart steps={[0, 1, 2, 3].map(step)} sensors={sensors} />);
    expect(screen.getByText(new RegExp(`with ${String(sensors)} sensors neither each step's length nor each foot's stride is known`))).toBeInTheDocument();
    expect(screen.queryByText(/analyse the recording again/)).not.toBeInTheDocument();
    expect(plotted).toHaveLength(0);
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

  it("moves, widens and narrows the tilt window inside the walk", () => {
    const walk: [number, number] = [0, 100];
    expect(moveWindow([10, 20], walk, "later")).toEqual([15, 25]);
    expect(moveWindow([10, 20], walk, "earlier")).toEqual([5, 15]);
    expect(moveWindow([2, 12], walk, "earlier")).toEqual([0, 10]); // stops at the start
    expect(moveWindow([85, 95], walk, "later")).toEqual([90, 100]); // stops at the end
    expect(moveWindow([10, 20], walk, "wider")).toEqual([7.5, 22.5]);
    const narrow = moveWindow([10, 20], walk, "narrower");
    expect(narrow?.[0]).toBeCloseTo(15 - 10 / 3, 9);
    expect(narrow?.[1]).toBeCloseTo(15 + 10 / 3, 9);
    expect(moveWindow([50, 51], walk, "narrower")).toEqual([50, 51]); // 1 s at least
    expect(moveWindow([0, 80], walk, "wider")).toBeNull(); // the whole walk
    const fromWhole = moveWindow(null, walk, "narrower");
    expect(fromWhole?.[0]).toBeCloseTo(50 - 100 / 3, 9);
    expect(fromWhole?.[1]).toBeCloseTo(50 + 100 / 3, 9);
    expect(describeWindow([2, 10.55], walk)).toBe("Showing 2.0 to 10.6 s of a 100.0 s walk.");
    expect(describeWindow(null, walk)).toBe("Showing the whole 100.0 s walk.");
  });

  it("moves the tilt window from the keyboard, announced, and follows the mouse's slider", async () => {
    const time = Array.from({ length: 2001 }, (_, i) => i * 0.05); // 100 s at 20 Hz
    const strikes = (from: number) => Array.from({ length: 80 }, (_, i) => from + 1.2 * i);
    const walk = { ...traces, time_s: time, heel_strikes_s: { left: strikes(3), right: strikes(3.6) } };
    resetPlotly();
    const user = userEvent.setup();
    render(<TiltChart traces={walk} />);
    await waitFor(() => expect(plotted.length).toBeGreaterThan(0));
    const status = screen.getByText(/^Showing/);
    expect(status).toHaveAttribute("role", "status");
    expect(status).toHaveTextContent("Showing 2.0 to 9.4 s of a 100.0 s walk.");
    expect(screen.getByRole("group", { name: /Time window of the tilt chart/ })).toBeInTheDocument();
    // keyboard only: Tab to "Later", Enter
    const later = screen.getByRole("button", { name: /Later/ });
    while (document.activeElement !== later) await user.tab();
    await user.keyboard("{Enter}");
    expect(status).toHaveTextContent("Showing 5.7 to 13.1 s of a 100.0 s walk.");
    await waitFor(() => expect(plotted.at(-1)?.layout.xaxis?.range?.[0]).toBeCloseTo(5.7, 6));
    // the mouse drags the slider (the chart's plotly_relayout handler): the buttons go on from there
    plotlyHandler(plotted.at(-1)?.el, "plotly_relayout")?.({ "xaxis.range": [50, 60] });
    await waitFor(() => expect(status).toHaveTextContent("Showing 50.0 to 60.0 s"));
    await user.click(screen.getByRole("button", { name: "Wider" }));
    expect(status).toHaveTextContent("Showing 47.5 to 62.5 s");
    await user.click(screen.getByRole("button", { name: "Whole walk" }));
    expect(status).toHaveTextContent("Showing the whole 100.0 s walk.");
    await waitFor(() => expect(plotted.at(-1)?.layout.xaxis?.autorange).toBe(true));
  });
});
