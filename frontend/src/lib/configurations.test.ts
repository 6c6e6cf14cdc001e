import { describe, expect, it } from "vitest";
import {
  analysedLocation,
  duplicateLocations,
  LEG_LOCATIONS,
  PELVIS_LOCATIONS,
  possibleConfigurations,
  recommendedConfiguration,
} from "./configurations";

describe("sensor configurations", () => {
  it("recommends 4 sensors when both shanks and thighs are mapped", () => {
    const locs = ["left_shank", "right_shank", "left_thigh", "right_thigh"];
    expect(possibleConfigurations(locs).map((c) => c.key)).toEqual(["4", "3-left", "3-right", "2"]);
    expect(recommendedConfiguration(locs)?.key).toBe("4");
  });
  it("recommends 3 sensors with the measured thigh", () => {
    const locs = ["left_shank", "right_shank", "right_thigh", null];
    expect(possibleConfigurations(locs).map((c) => c.key)).toEqual(["3-right", "2"]);
    expect(recommendedConfiguration(locs)?.thigh).toBe("right");
  });
  it("needs both shanks", () => {
    expect(recommendedConfiguration(["left_shank", "left_thigh", "right_thigh"])).toBeUndefined();
    expect(recommendedConfiguration(["left_shank", "right_shank"])?.sensors).toBe(2);
  });
  it("finds a location given to two sensors", () => {
    expect(duplicateLocations({ a: "left_shank", b: "left_shank", c: null })).toEqual(["left_shank"]);
  });
  it("counts the pelvis' names as one place and keeps a pelvis sensor out of the configurations", () => {
    expect(duplicateLocations({ a: "lumbar", b: "sacrum", c: "left_shank" })).toEqual(["pelvis"]);
    expect(duplicateLocations({ a: "lumbar", b: "left_shank" })).toEqual([]);
    expect(recommendedConfiguration(["left_shank", "right_shank", "left_thigh", "lumbar"])?.key).toBe("3-left");
  });
  it("offers the legs shanks first, left before right, and the pelvis under its three names", () => {
    expect(LEG_LOCATIONS).toEqual(["left_shank", "right_shank", "left_thigh", "right_thigh"]);
    expect(PELVIS_LOCATIONS).toEqual(["pelvis", "sacrum", "lumbar"]);
  });
  it("sends leg and pelvis locations, and null for any other", () => {
    expect(["left_thigh", "lumbar", "pelvis", "chest", null].map(analysedLocation)).toEqual([
      "left_thigh",
      "lumbar",
      "pelvis",
      null,
      null,
    ]);
  });
});
