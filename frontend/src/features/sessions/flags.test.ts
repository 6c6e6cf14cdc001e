import { describe, expect, it } from "vitest";
import {
  countFlags,
  describeFlags,
  excludedFlagsOf,
  explainFlag,
  isExcluded,
  sessionFlags,
  storedWithoutStrides,
  stridesMeasured,
} from "./flags";

describe("flag explanations", () => {
  it("explains known flags and falls back to readable text", () => {
    expect(explainFlag("turning")).toBe("taken while turning");
    expect(explainFlag("new_flag")).toBe("new flag");
  });
  it("tells whether a step is kept out of the means", () => {
    expect(isExcluded(["turning"])).toBe(true);
    expect(isExcluded(["weak_anchor", "backward"])).toBe(false);
    expect(describeFlags([])).toBe("Included in the means.");
    expect(describeFlags(["turning", "clipped"])).toBe(
      "Excluded from the means: taken while turning; a sensor reached the end of its range (clipping).",
    );
    expect(describeFlags(["weak_anchor"])).toMatch(/^Included in the means \(note:/);
  });
  it("follows the analysis's own excluded flags: clipped impacts are informational with 3 or 4 sensors", () => {
    const geometry = excludedFlagsOf({ excluded_flags: ["gyro_clipped", "turning"] });
    expect(isExcluded(["clipped"], geometry)).toBe(false);
    expect(describeFlags(["clipped"], geometry)).toMatch(/^Included in the means \(note: a sensor reached/);
    expect(isExcluded(["clipped", "gyro_clipped"], geometry)).toBe(true);
    expect(explainFlag("gyro_clipped")).toMatch(/gyroscope/);
    const integration = excludedFlagsOf({ excluded_flags: ["clipped", "gyro_clipped"] });
    expect(isExcluded(["clipped"], integration)).toBe(true);
    expect(excludedFlagsOf(undefined)).toBeUndefined(); // no result yet: the default rule
  });
  it("counts flags, most frequent first", () => {
    expect(countFlags([{ flags: ["turning"] }, { flags: ["turning", "bout_start"] }, { flags: [] }])).toEqual([
      ["turning", 2],
      ["bout_start", 1],
    ]);
  });
  it("says an informational flag on every step once, but keeps an excluding one on the rows", () => {
    const anchored = [{ flags: ["weak_anchor"] }, { flags: ["weak_anchor", "turning"] }];
    expect(sessionFlags(anchored)).toEqual(["weak_anchor"]);
    const allTurning = [{ flags: ["turning"] }, { flags: ["turning", "bout_start"] }];
    expect(sessionFlags(allTurning)).toEqual([]);
    expect(sessionFlags([{ flags: ["unsynchronised", "turning"] }])).toEqual(["unsynchronised"]);
  });
});

describe("an analysis without a common clock stored before each foot's strides were kept", () => {
  const u = ["unsynchronised"];
  const step = (length_m: number | null, duration_s: number | null, stride_m: number | null) => ({ length_m, duration_s, stride_m, flags: u });
  it("is told by its steps' stored lengths and times, not by a missing stride", () => {
    // before migration 2026_12_24_1230: lengths and times spanning the two clocks, no stride
    expect(storedWithoutStrides([step(0.6, 0.65, null), step(0.62, 0.64, null)])).toBe(true);
    expect(storedWithoutStrides([step(null, 0.65, null)])).toBe(true);
    // today, 2 sensors: the strides, no length or time
    expect(storedWithoutStrides([step(null, null, 1.2), step(null, null, 1.25)])).toBe(false);
    // today, 3 or 4 sensors: neither (the geometry measures no stride per foot)
    expect(storedWithoutStrides([step(null, null, null), step(null, null, null)])).toBe(false);
    // one clock: nothing is missing
    expect(storedWithoutStrides([{ length_m: 0.6, duration_s: 0.6, stride_m: null, flags: [] }])).toBe(false);
  });
  it("gets the strides by analysing again with 2 sensors only", () => {
    expect([2, 3, 4].map(stridesMeasured)).toEqual([true, false, false]);
  });
});
