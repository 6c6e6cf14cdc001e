import { describe, expect, it } from "vitest";
import { visitDateAxis } from "./date-axis";

describe("visitDateAxis", () => {
  it("ticks one visit in whole days, a few days either side (not milliseconds)", () => {
    expect(visitDateAxis(["2026-03-02T09:30:00Z"])).toEqual({
      range: ["2026-02-27", "2026-03-06"],
      dtick: 86_400_000,
      tickformat: "%d %b",
    });
  });

  it("ticks visits of one week in days, and leaves longer spans to Plotly with date labels", () => {
    expect(visitDateAxis(["2026-03-02T09:30:00Z", null, "2026-03-06T10:00:00Z"]).dtick).toBe(86_400_000);
    expect(visitDateAxis(["2025-01-01T00:00:00Z", "2026-03-06T10:00:00Z"])).toEqual({ tickformat: "%d %b %Y" });
    expect(visitDateAxis([])).toEqual({});
  });
});
