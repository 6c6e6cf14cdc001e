import { render, screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { sessionMetrics, sided, summary } from "@/testing/session-metrics";
import type { Step } from "../api/sessions";
import { CoverageNotice, MetricsCards } from "./session-tables";

const noSwap = { split_s: null, before_left_m: null, before_right_m: null, after_left_m: null, after_right_m: null };
const metrics = (swapped: boolean) =>
  sessionMetrics({
    step_length_m: sided(0.68),
    step_length_asymmetry_pct: 0.1,
    step_length_symmetry_index_pct: 0.1,
    side_consistency: { swapped, ...noSwap },
  });

describe("MetricsCards", () => {
  it("says the sides swap instead of showing a symmetric-looking asymmetry", () => {
    render(<MetricsCards metrics={metrics(true)} steps={[]} sensors={4} />);
    expect(screen.getByText("left/right swap")).toBeInTheDocument();
    expect(screen.queryByText("0.1 %")).not.toBeInTheDocument();
    expect(screen.getByText(/no per-side values/)).toBeInTheDocument();
  });
  it("shows the asymmetry when the sides are consistent", () => {
    render(<MetricsCards metrics={metrics(false)} steps={[]} sensors={4} />);
    expect(screen.getByText("0.1 %")).toBeInTheDocument();
  });
});

const coverage = (used: number, found: number, partial: boolean, few = false) => ({
  n_steps: found,
  n_included: used,
  share: used / found,
  partial,
  few,
  min_steps: 10,
});

describe("what the means rest on", () => {
  const pdFog = {
    ...metrics(false),
    n_steps: 74,
    n_steps_included: 12,
    n_steps_by_flag: { turning: 58, bout_start: 4, freezing: 3 },
    excluded_flags: ["bout_start", "turning"],
  };
  it("warns visibly when the means rest on fewer than half of the steps, and says why", () => {
    render(
      <>
        <CoverageNotice metrics={pdFog} coverage={coverage(12, 74, true)} />
        <MetricsCards metrics={pdFog} coverage={coverage(12, 74, true)} steps={[]} sensors={4} />
      </>,
    );
    const note = screen.getByRole("note", { name: "What the means rest on" });
    expect(note).toHaveTextContent("These means rest on 12 of the 74 steps (16 %)");
    expect(note).toHaveTextContent("58 taken while turning, 4 first step of a walking bout");
    expect(note).not.toHaveTextContent("freezing"); // informational: not a reason a step was left out
    // every mean says what it rests on
    expect(screen.getAllByText(/from 60 of 74 steps — see the warning/).length).toBeGreaterThan(0);
    expect(screen.getByText(/the means rest on 16 % of the steps/)).toBeInTheDocument();
  });
  it("the asymmetry tiles say what they rest on and are marked partial like the other means", () => {
    const sides = (l: number, r: number) => ({
      both: summary(40, { n: l + r }),
      left: summary(40, { n: l }),
      right: summary(41, { n: r }),
    });
    const m = {
      ...pdFog,
      step_length_m: { both: summary(0.6), left: { ...summary(0.5), n: 7 }, right: { ...summary(0.7), n: 5 } },
      swing_pct: sides(4, 3),
      gait_asymmetry_pct: 1.5,
    };
    render(<MetricsCards metrics={m} coverage={coverage(12, 74, true)} steps={[]} sensors={4} />);
    const tile = (label: string) => screen.getByText(label).closest("li");
    expect(tile("Step length asymmetry")).toHaveTextContent("from 12 of 74 steps (left 7 · right 5) — see the warning");
    expect(tile("Step length asymmetry")).toHaveClass("metric-card--partial");
    expect(tile("Gait asymmetry (Plotnik)")).toHaveTextContent(
      "from the swing times of 7 gait cycles (left 4 · right 3) of 74 steps — see the warning",
    );
    expect(tile("Gait asymmetry (Plotnik)")).toHaveClass("metric-card--partial");
    // no margin is invented: the analysis gives the asymmetries none
    expect(tile("Gait asymmetry (Plotnik)")).not.toHaveTextContent("±");
  });
  it("says nothing extra when most steps are in the means", () => {
    render(<CoverageNotice metrics={pdFog} coverage={coverage(60, 74, false)} />);
    expect(screen.queryByRole("note")).not.toBeInTheDocument();
  });
  it("without a common clock: no left/right split, no double support, the step time from the strides", () => {
    const separate = { ...metrics(false), clocks: { verdict: "separate" as const } };
    render(<MetricsCards metrics={separate} steps={unsynchronised(1.3)} sensors={2} />);
    expect(screen.getAllByText(/the left\/right split is not known/).length).toBe(3);
    expect(screen.getByText(/half of each foot's stride time/)).toBeInTheDocument();
    expect(screen.getAllByText("not known")).toHaveLength(2); // double support, step length asymmetry
    expect(screen.queryByText(/left 0.680/)).not.toBeInTheDocument();
  });
  // steps without a common clock: as stored today (no length, no step time; `stride_m` with 2 sensors, none with
  // 3 or 4) or, `stored`, before each foot's strides were kept (lengths and times that span the two clocks)
  const unsynchronised = (stride_m: number | null, stored?: { length_m: number; duration_s: number }): Step[] =>
    [0, 1, 2, 3].map((index) => ({
      index,
      side: index % 2 === 0 ? "right" : "left",
      heel_strike_s: index,
      length_m: stored?.length_m ?? null,
      duration_s: stored?.duration_s ?? null,
      stride_m,
      flags: ["unsynchronised"],
    }));
  const before = { length_m: 0.61, duration_s: 0.648 };
  it("without a common clock, stored before each foot's strides were kept: the step time is not known", () => {
    // its stored mean step time is the mean of steps that span the two clocks, not half of each stride
    const separate = { ...metrics(false), clocks: { verdict: "separate" as const }, step_time_s: sided(0.648) };
    render(<MetricsCards metrics={separate} steps={unsynchronised(null, before)} sensors={2} />);
    const time = screen.getByText("Step time").closest("li");
    expect(time).toHaveTextContent(/^Step timenot knownno common clock: the left\/right split is not known; analysed before/);
    expect(screen.queryByText(/0\.648/)).not.toBeInTheDocument();
    expect(screen.queryByText(/half of each foot's stride time/)).not.toBeInTheDocument();
    expect(screen.getAllByText("not known")).toHaveLength(3); // and double support, step length asymmetry
  });
  it("without a common clock, analysed with the strides: the step time is half of each stride", () => {
    const separate = { ...metrics(false), clocks: { verdict: "separate" as const }, step_time_s: sided(0.648) };
    render(<MetricsCards metrics={separate} steps={unsynchronised(1.3)} sensors={2} />);
    expect(screen.getByText("Step time").closest("li")).toHaveTextContent(/0\.648 ± 0\.050 s.*half of each foot's stride time/);
  });
  it.each([3, 4])("a fresh %i-sensor analysis without a common clock: step time not known, no advice to analyse again", (sensors) => {
    // what the 3- and 4-sensor geometry stores without a clock: no stride per foot, no step time (n = 0)
    const separate = { ...metrics(false), clocks: { verdict: "separate" as const }, step_time_s: sided(null) };
    render(<MetricsCards metrics={separate} steps={unsynchronised(null)} sensors={sensors} />);
    const time = screen.getByText("Step time").closest("li");
    expect(time).toHaveTextContent(/^Step timenot knownno common clock: the left\/right split is not known$/);
    expect(screen.queryByText(/analyse again|analysed before|half of each foot's stride time/)).not.toBeInTheDocument();
  });
  it("a 4-sensor analysis stored before the strides were kept: the step time is not known, analysing again would not give it", () => {
    const separate = { ...metrics(false), clocks: { verdict: "separate" as const }, step_time_s: sided(0.648) };
    render(<MetricsCards metrics={separate} steps={unsynchronised(null, before)} sensors={4} />);
    expect(screen.getByText("Step time").closest("li")).toHaveTextContent(/^Step timenot knownno common clock: the left\/right split is not known$/);
    expect(screen.queryByText(/0\.648/)).not.toBeInTheDocument();
  });
});
