import { describe, expect, it } from "vitest";
import { countFlags, describeFlags, explainFlag, isExcluded } from "./flags";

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
  it("counts flags, most frequent first", () => {
    expect(countFlags([{ flags: ["turning"] }, { flags: ["turning", "bout_start"] }, { flags: [] }])).toEqual([
      ["turning", 2],
      ["bout_start", 1],
    ]);
  });
});
