import { describe, expect, it } from "vitest";
import type { MetricTrend } from "@/lib/trends";
import { trendAnalysis, trendPoint as point } from "@/testing/trends";
import { pointText, trendTraces, UNRELIABLE_COLOR } from "./trend-traces";

const trend: MetricTrend = {
  metric: "step_length_m",
  label: "Step length",
  unit: "m",
  mcid: [{ label: "meaningful", value: 0.036, source: "PD" }],
  series: [
    {
      key: "4 sensors · best · medication OFF · straight_walk",
      label: "medication OFF · straight walk",
      condition: "medication OFF",
      test: "straight_walk",
      config: { sensors: 4, thigh: null, method: "best" },
      points: [
        point(1, 0.5),
        point(2, 0.3, { reliable: false, uncertainty: 0.09 }),
        point(3, 0.6, { change: 0.1, mcid_level: "meaningful", real_change: true }),
      ],
    },
  ],
};
const visitAt = new Map([1, 2, 3].map((i) => [`v${String(i)}`, `2026-0${String(i)}-01T10:00:00Z`]));

describe("trendTraces", () => {
  const traces = trendTraces(trend, visitAt, new Map());
  it("keeps unreliable visits off the line, hollow and grey", () => {
    expect(traces.map((t) => t.name)).toEqual([
      "medication OFF · straight walk",
      "medication OFF · straight walk — unreliable (too few steps)",
    ]);
    expect(traces[0]?.y).toEqual([0.5, 0.6]);
    expect(traces[0]?.mode).toBe("lines+markers");
    expect(traces[1]?.mode).toBe("markers");
    expect(traces[1]?.marker?.color).toBe(UNRELIABLE_COLOR);
    expect(traces[1]?.marker?.symbol).toEqual(["circle-open"]);
  });
  it("draws ± the 95 % margin and a star only for a real change", () => {
    expect(traces[0]?.error_y?.array).toEqual([1.96 * 0.01, 1.96 * 0.01]);
    expect(traces[0]?.marker?.symbol).toEqual(["circle", "star"]);
    expect(traces[1]?.error_y).toBeUndefined();
  });
});

describe("pointText", () => {
  it("says a visit's left/right split is not known without a common clock", () => {
    const analysis = trendAnalysis(1, { n_steps_used: 226, n_steps_found: 228, split_unknown: true });
    expect(pointText(point(1, 0.61), analysis)).toContain("no common clock between the leg sensors: left/right split not known");
    expect(pointText(point(1, 0.61), { ...analysis, split_unknown: false })).not.toContain("common clock");
  });
});
