import { describe, expect, it } from "vitest";
import { formatMetric, paperNote } from "./components/compare-panel";

const best4 = { id: "b4", sensors: 4, thigh: null, method: "best" };
const best2 = { id: "b2", sensors: 2, thigh: null, method: "best" };
const paper4 = { id: "p4", sensors: 4, thigh: null, method: "paper" };

describe("paperNote", () => {
  it("names the published reference method and its distance from the default on this recording", () => {
    expect(paperNote([best4, best2, paper4], { b4: 0.68, b2: 0.7, p4: 0.28 }, "b4")).toBe(
      "The paper's method is the published reference method (Nouriani, McGovern & Rajamani): on this recording its step length is 0.28 m, 0.40 m shorter than the improved estimator's 0.68 m. Trends and reports show the method chosen in the clinic's settings (the improved estimator unless changed).",
    );
  });
  it("says nothing without a paper analysis, and what it can without the default's value", () => {
    expect(paperNote([best4, best2], { b4: 0.68, b2: 0.7 })).toBeUndefined();
    expect(paperNote([paper4], { p4: 0.28 }, "p4")).toMatch(/published reference method.*more accurate/);
  });
});

describe("formatMetric", () => {
  it("rounds side-by-side values as the metric tiles do", () => {
    expect(formatMetric("double_support_pct", 36.393)).toBe("36.4");
    expect(formatMetric("cadence_spm", 112.346)).toBe("112.3");
    expect(formatMetric("gait_speed_mps", 1.2345)).toBe("1.23");
    expect(formatMetric("step_length_m", 0.61234)).toBe("0.612");
    expect(formatMetric("n_steps", 74)).toBe("74");
    expect(formatMetric("step_length_asymmetry_pct", null)).toBe("–");
  });
});
