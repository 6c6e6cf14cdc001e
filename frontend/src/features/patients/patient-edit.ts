/** The patient edit form's values, and the PATCH body of what changed (null clears a field). */
import type { Schemas } from "@/api/client";

type Patient = Schemas["PatientOut"];
export type PatientPatch = Schemas["PatientPatch"];

export const BODY_SIZE_FIELDS = ["height_m", "shank_left_m", "shank_right_m", "thigh_left_m", "thigh_right_m"] as const;
type BodyKey = (typeof BODY_SIZE_FIELDS)[number];
type TextKey = "name" | "birth_date" | "diagnosis";

export type EditValues = Record<TextKey | BodyKey, string> & { sex: Patient["sex"] };

/** The form's starting values: the patient as stored (empty text for a missing value). */
export function editValues(p: Patient): EditValues {
  const text = (v: string | number | null | undefined) => (v === null || v === undefined ? "" : String(v));
  return {
    name: p.name,
    birth_date: text(p.birth_date),
    diagnosis: text(p.diagnosis),
    sex: p.sex,
    height_m: text(p.height_m),
    shank_left_m: text(p.shank_left_m),
    shank_right_m: text(p.shank_right_m),
    thigh_left_m: text(p.thigh_left_m),
    thigh_right_m: text(p.thigh_right_m),
  };
}

/** Only the fields the user changed; an emptied optional field becomes null (cleared). */
export function patientPatch(before: Patient, values: EditValues): PatientPatch {
  const patch: PatientPatch = {};
  const name = values.name.trim();
  if (name !== before.name) patch.name = name;
  if (values.sex !== before.sex) patch.sex = values.sex;
  const birth = values.birth_date || null;
  if (birth !== (before.birth_date ?? null)) patch.birth_date = birth;
  const diagnosis = values.diagnosis.trim() || null;
  if (diagnosis !== (before.diagnosis ?? null)) patch.diagnosis = diagnosis;
  for (const key of BODY_SIZE_FIELDS) {
    const raw = values[key].trim();
    const value = raw === "" ? null : Number(raw);
    if (value !== (before[key] ?? null)) patch[key] = value;
  }
  return patch;
}

/** True when the change touches the height or a segment length, on which every step length depends. */
export function changesBodySize(patch: PatientPatch): boolean {
  return BODY_SIZE_FIELDS.some((key) => key in patch);
}

type BodyLengths = Pick<Patient, BodyKey>;

/** The body size an analysis runs with, as the server takes it from the patient. */
export interface AnalysisBody {
  height_m: number | null;
  shank_m: number | null;
  thigh_m: number | null;
}

/**
 * What an analysis uses of the patient's lengths, as the server's `analyses.service._body_size` does: each
 * segment's left and right values averaged, and the segment lengths only when a shank and a thigh length are
 * both known (otherwise all of them come from the height).
 */
export function analysisBody(p: BodyLengths): AnalysisBody {
  const mean = (a: number | null | undefined, b: number | null | undefined) => {
    const known = [a, b].filter((v): v is number => v !== null && v !== undefined);
    return known.length === 0 ? null : known.reduce((sum, v) => sum + v, 0) / known.length;
  };
  const shank = mean(p.shank_left_m, p.shank_right_m);
  const thigh = mean(p.thigh_left_m, p.thigh_right_m);
  const both = shank !== null && thigh !== null;
  return { height_m: p.height_m ?? null, shank_m: both ? shank : null, thigh_m: both ? thigh : null };
}

/**
 * True when the change alters what the analyses use (a re-analysis would give other step lengths); false for a
 * shank length changed while no thigh length is known, which the analyses do not use.
 */
export function changesAnalysisBody(before: BodyLengths, patch: PatientPatch): boolean {
  const after: BodyLengths = { ...before };
  for (const key of BODY_SIZE_FIELDS) if (key in patch) after[key] = patch[key] ?? null;
  const [a, b] = [analysisBody(before), analysisBody(after)];
  return a.height_m !== b.height_m || a.shank_m !== b.shank_m || a.thigh_m !== b.thigh_m;
}

/**
 * Why the typed segment lengths will not be used, or undefined when they will (or none is typed): the analyses
 * use measured lengths only as a shank and a thigh pair.
 */
export function unusedSegmentLengths(values: Pick<EditValues, BodyKey>): string | undefined {
  const typed = (key: BodyKey) => values[key].trim() !== "";
  const shank = typed("shank_left_m") || typed("shank_right_m");
  const thigh = typed("thigh_left_m") || typed("thigh_right_m");
  if (shank === thigh) return undefined;
  const [given, missing] = shank ? ["shank", "thigh"] : ["thigh", "shank"];
  return `The ${given} lengths are not used without a ${missing} length: the analysis then estimates all segment lengths from the height. Give a ${missing} length too to use measured lengths.`;
}
