import { describe, expect, it } from "vitest";
import {
  isRealChange,
  mcidBand,
  reachesMcid,
  sdErrorBars,
  sdLabel,
  stepsUsedLabel,
  trendDirection,
  uncertaintyBars,
  visitDates,
  type TrendAnalysis,
  type TrendPoint,
} from "./trends";
import { trendAnalysis, trendPoint } from "@/testing/trends";

function point(value: number | null, sd: number | null, n: number | null = 40, uncertainty: number | null = null): TrendPoint {
  return trendPoint(1, value, { sd, n, uncertainty });
}

function analysis(used: number | null, found: number | null, exclusions: [string, number][] = []): TrendAnalysis {
  const excluded = exclusions.map(([label, count]) => ({ flag: label, label, count }));
  return trendAnalysis(1, { n_steps_found: found, n_steps_used: used, exclusions: excluded });
}

describe("visits and MCIDs", () => {
  it("finds each point's visit date in the trends' visit list", () => {
    const dates = visitDates({
      visits: [
        { visit_id: "v1", visit_at: "2026-01-05T10:00:00Z", condition: null, test: "straight_walk", test_label: "straight walk" },
        { visit_id: "v2", visit_at: "2026-02-05T10:00:00Z", condition: "medication ON", test: "tug", test_label: "tug" },
      ],
    });
    expect(dates.get("v2")).toBe("2026-02-05T10:00:00Z");
    expect(dates.get("nope")).toBeUndefined();
  });
  it("a point is clinically meaningful when its change reaches an MCID level", () => {
    expect(reachesMcid({ mcid_level: "small" })).toBe(true);
    expect(reachesMcid({ mcid_level: null })).toBe(false);
  });
});

describe("trendDirection", () => {
  it("compares the last value with the one before, ignoring missing values", () => {
    expect(trendDirection([0.5, null, 0.56])).toBe("up");
    expect(trendDirection([0.6, 0.55])).toBe("down");
  });
  it("calls a change smaller than the MCID stable", () => {
    expect(trendDirection([0.55, 0.57], 0.036)).toBe("stable");
    expect(trendDirection([0.55, 0.59], 0.036)).toBe("up");
  });
  it("needs two values", () => {
    expect(trendDirection([])).toBe("unknown");
    expect(trendDirection([0.5, null])).toBe("unknown");
  });
});

describe("mcidBand", () => {
  it("is the first visit's value ± the MCID", () => {
    const band = mcidBand([null, 0.6, 0.7], 0.036);
    expect(band?.reference).toBe(0.6);
    expect(band?.lower).toBeCloseTo(0.564);
    expect(band?.upper).toBeCloseTo(0.636);
  });
  it("is absent without a MCID or without values", () => {
    expect(mcidBand([0.6], undefined)).toBeUndefined();
    expect(mcidBand([null], 0.036)).toBeUndefined();
  });
});

describe("sdErrorBars", () => {
  it("is one ± SD per point, null where a point has none", () => {
    expect(sdErrorBars([point(0.6, 0.04), point(0.62, null), point(null, 0.05)])).toEqual([0.04, null, null]);
  });
  it("is absent when no point has an SD (gait speed, cadence)", () => {
    expect(sdErrorBars([point(1.0, null), point(1.1, null)])).toBeUndefined();
    expect(sdErrorBars([])).toBeUndefined();
  });
});

describe("sdLabel", () => {
  it("says the SD and n for the hover text", () => {
    expect(sdLabel(point(0.6, 0.0451, 42))).toBe(" ± 0.045 (n = 42)");
    expect(sdLabel(point(0.6, 0.0451, null))).toBe(" ± 0.045");
    expect(sdLabel(point(1.0, null))).toBe("");
  });
});

describe("what a visit's value rests on", () => {
  it("says the steps used of found with the two main reasons", () => {
    expect(stepsUsedLabel(analysis(35, 116, [["turning", 71], ["first step of a walk", 6], ["stumble", 1]]))).toBe(
      "35 of 116 steps used (71 turning, 6 first step of a walk)",
    );
    expect(stepsUsedLabel(analysis(40, 40))).toBe("40 of 40 steps used");
    expect(stepsUsedLabel(analysis(null, null))).toBe("");
  });
  it("draws ± the 95 % margin of each value, not the SD of the steps", () => {
    expect(uncertaintyBars([point(0.6, 0.04, 60, 0.008), point(0.62, 0.04, 60, null)])).toEqual([1.96 * 0.008, null]);
    expect(uncertaintyBars([point(0.6, 0.04)])).toBeUndefined();
  });
  it("calls only a change beyond both the MCID and the margin real", () => {
    expect(isRealChange({ real_change: true })).toBe(true);
    expect(isRealChange({ real_change: false })).toBe(false);
    expect(isRealChange({ real_change: null })).toBe(false);
  });
});
