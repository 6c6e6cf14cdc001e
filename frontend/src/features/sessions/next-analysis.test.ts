import { describe, expect, it } from "vitest";
import { tooFewSensors } from "@/lib/configurations";
import { nextAnalysis } from "./next-analysis";

const recording = {
  sensors: [
    { name: "device_A", proposed_location: "left_shank" },
    { name: "device_B", proposed_location: "right_shank" },
    { name: "device_C", proposed_location: "left_thigh" },
    { name: "device_D", proposed_location: null },
  ],
};

const analysis = (status: "queued" | "running" | "done" | "failed", extra: object = {}) => ({
  sensors: 3,
  thigh: "left",
  method: "paper",
  status,
  parameters: { mapping: { device_A: "left_shank", device_B: "right_shank", device_D: "left_thigh" } },
  ...extra,
});

describe("nextAnalysis", () => {
  it("offers to analyse a never-analysed recording with the richest configuration its proposals allow", () => {
    expect(nextAnalysis(recording, [])).toEqual({
      kind: "analyse",
      body: { sensors: 3, thigh: "left", method: "best" },
      config: "3 sensors (left thigh) · improved estimator",
    });
  });

  it("retries a failed analysis with its configuration, method and mapping (ignored sensors stay ignored)", () => {
    expect(nextAnalysis(recording, [analysis("failed"), analysis("failed", { sensors: 2, thigh: null })])).toEqual({
      kind: "retry",
      body: {
        sensors: 3,
        thigh: "left",
        method: "paper",
        mapping: { device_A: "left_shank", device_B: "right_shank", device_C: null, device_D: "left_thigh" },
      },
      config: "3 sensors (left thigh) · paper's method",
    });
  });

  it("offers nothing while an analysis is queued or running, or once one is done", () => {
    for (const status of ["queued", "running", "done"] as const) {
      expect(nextAnalysis(recording, [analysis(status), analysis("failed")])).toBeNull();
      expect(nextAnalysis(recording, [analysis("failed"), analysis(status)])).toBeNull();
    }
  });

  it("says when no configuration is possible without choosing the sensors' locations", () => {
    const unmapped = {
      sensors: [
        { name: "x", proposed_location: null },
        { name: "y", proposed_location: null },
      ],
    };
    expect(nextAnalysis(unmapped, [])).toEqual({ kind: "unmapped" });
  });

  it("says a recording with fewer than two sensors cannot be analysed, instead of asking for a new mapping", () => {
    const one = { sensors: [{ name: "device_EB942CED9472", proposed_location: null }] };
    expect(nextAnalysis(one, [])).toEqual({ kind: "too_few_sensors", count: 1 });
    expect(tooFewSensors(1)).toBe(
      "This recording has only one sensor: an analysis needs one on each shank (left and right; thighs optional).",
    );
    // two unmapped sensors can still be mapped: the upload step is offered
    const two = { sensors: [...one.sensors, { name: "device_C81F3D2E1A07", proposed_location: null }] };
    expect(nextAnalysis(two, [])).toEqual({ kind: "unmapped" });
  });
});
