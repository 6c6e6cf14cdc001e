import { describe, expect, it } from "vitest";
import { mcidBand, trendDirection } from "./trends";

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
