import { describe, expect, it } from "vitest";
import { summarizeTraces } from "./chart";

describe("summarizeTraces (the charts' text alternative)", () => {
  it("gives each trace its number of points and its range, with the axis quantity and unit", () => {
    expect(
      summarizeTraces(
        [
          { name: "left steps", x: [1, 2, 3], y: [0.612, 0.7, 0.7714] },
          { name: "right steps", x: [1.5], y: [0.65] },
        ],
        "step length (m)",
      ),
    ).toBe("left steps: 3 points, step length 0.612 to 0.771 m; right steps: 1 point, step length 0.650 m.");
  });

  it("skips missing values and says when a trace has none", () => {
    expect(
      summarizeTraces([{ name: "cadence", x: [1, 2], y: [null, 112.4] }, { x: [], y: [] }], "cadence (steps/min)"),
    ).toBe("cadence: 2 points, cadence 112 steps/min; series 2: 0 points, no values.");
  });
});
