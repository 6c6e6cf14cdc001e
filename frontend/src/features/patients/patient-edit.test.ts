import { describe, expect, it } from "vitest";
import { analysisBody, changesAnalysisBody, changesBodySize, editValues, patientPatch, unusedSegmentLengths } from "./patient-edit";

const ADA = {
  id: "p1",
  mrn: "MRN-1",
  name: "Ada Example",
  sex: "female" as const,
  birth_date: "1950-01-02",
  height_m: 1.65,
  shank_left_m: 0.41,
  shank_right_m: null,
  thigh_left_m: null,
  thigh_right_m: null,
  diagnosis: "PD",
  notes: null,
  created_at: "2026-01-01T00:00:00Z",
  updated_at: "2026-01-01T00:00:00Z",
};

describe("patientPatch", () => {
  it("sends nothing when nothing changed", () => {
    const patch = patientPatch(ADA, editValues(ADA));
    expect(patch).toEqual({});
    expect(changesBodySize(patch)).toBe(false);
  });

  it("sends only the changed fields, an emptied one as null", () => {
    const values = { ...editValues(ADA), diagnosis: "  ", birth_date: "1950-01-03", shank_right_m: "0.42" };
    expect(patientPatch(ADA, values)).toEqual({ diagnosis: null, birth_date: "1950-01-03", shank_right_m: 0.42 });
  });

  it("marks a change of height or a segment length (every step length depends on them)", () => {
    expect(changesBodySize(patientPatch(ADA, { ...editValues(ADA), height_m: "1.70" }))).toBe(true);
    expect(changesBodySize(patientPatch(ADA, { ...editValues(ADA), shank_left_m: "" }))).toBe(true);
    expect(changesBodySize(patientPatch(ADA, { ...editValues(ADA), name: "Ada E. Example" }))).toBe(false);
    // the same number typed differently is no change
    expect(patientPatch(ADA, { ...editValues(ADA), height_m: "1.650" })).toEqual({});
  });
});

describe("what the analyses use of the body size", () => {
  // the server's analyses.service._body_size: sides averaged, segment lengths only as a shank-and-thigh pair
  it("uses segment lengths only when a shank and a thigh length are both known, each side pair averaged", () => {
    expect(analysisBody(ADA)).toEqual({ height_m: 1.65, shank_m: null, thigh_m: null });
    const measured = { ...ADA, shank_right_m: 0.43, thigh_left_m: 0.44 };
    expect(analysisBody(measured)).toEqual({ height_m: 1.65, shank_m: 0.42, thigh_m: 0.44 });
  });

  it("does not call a shank change without any thigh length a change of what the analyses use", () => {
    expect(changesAnalysisBody(ADA, patientPatch(ADA, { ...editValues(ADA), shank_left_m: "0.45" }))).toBe(false);
    expect(changesAnalysisBody(ADA, patientPatch(ADA, { ...editValues(ADA), height_m: "1.70" }))).toBe(true);
    // the thigh that completes the pair makes the measured lengths count
    expect(changesAnalysisBody(ADA, patientPatch(ADA, { ...editValues(ADA), thigh_right_m: "0.46" }))).toBe(true);
  });

  it("says when typed lengths will not be used", () => {
    expect(unusedSegmentLengths(editValues(ADA))).toMatch(/^The shank lengths are not used without a thigh length/);
    expect(unusedSegmentLengths({ ...editValues(ADA), thigh_left_m: "0.45" })).toBeUndefined();
    expect(unusedSegmentLengths({ ...editValues(ADA), shank_left_m: "" })).toBeUndefined();
  });
});
