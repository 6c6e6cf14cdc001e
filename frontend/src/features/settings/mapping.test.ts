import { describe, expect, it } from "vitest";
import {
  isLocation,
  locationLabel,
  mappingSummary,
  normaliseDeviceId,
  parseMappingJson,
  starterMapping,
} from "./mapping";

describe("normaliseDeviceId", () => {
  it("spells every form of a MAC the same way", () => {
    for (const raw of ["eb:94:2c:ed:94:72", "EB942CED9472", " eb-94-2c-ed-94-72 ", "eb.94.2c.ed.94.72"]) {
      expect(normaliseDeviceId(raw)).toBe("EB:94:2C:ED:94:72");
    }
  });
  it("upper-cases serials and refuses what cannot be an id", () => {
    expect(normaliseDeviceId("si-000123")).toBe("SI-000123");
    expect(normaliseDeviceId("")).toBeNull();
    expect(normaliseDeviceId("bad id!")).toBeNull();
    expect(normaliseDeviceId("x".repeat(65))).toBeNull();
  });
});

describe("locations", () => {
  it("accepts lower case and underscores only", () => {
    expect(isLocation("left_shank")).toBe(true);
    expect(isLocation("lumbar")).toBe(true);
    expect(isLocation("Left Shank")).toBe(false);
    expect(isLocation("_x")).toBe(false);
  });
  it("labels them for people", () => {
    expect(locationLabel("left_shank")).toBe("Left shank");
  });
});

describe("column mappings", () => {
  it("starts from six columns per location", () => {
    const draft = starterMapping(["left_shank"]);
    expect(draft.columns).toHaveLength(6);
    expect(draft.columns.map((c) => `${c.quantity}_${c.axis}`)).toEqual([
      "acc_x",
      "acc_y",
      "acc_z",
      "gyr_x",
      "gyr_y",
      "gyr_z",
    ]);
    expect(starterMapping().columns).toHaveLength(12);
  });
  it("parses JSON objects and explains what is not one", () => {
    expect(parseMappingJson('{"time_column": "t", "columns": []}')).toEqual({
      ok: true,
      value: { time_column: "t", columns: [] },
    });
    const broken = parseMappingJson("{time_column: t}");
    expect(broken.ok).toBe(false);
    expect(!broken.ok && broken.error).toMatch(/^Not valid JSON/);
    expect(parseMappingJson("[1, 2]")).toEqual({
      ok: false,
      error: "The mapping must be a JSON object with time_column and columns.",
    });
  });
  it("summarises a saved mapping", () => {
    const draft = starterMapping();
    expect(mappingSummary({ ...draft })).toBe("2 sensors (left_shank, right_shank) · time: time (s) · ','");
    expect(mappingSummary({})).toBe("0 sensors () · time: ? (s) · ','");
  });
});
