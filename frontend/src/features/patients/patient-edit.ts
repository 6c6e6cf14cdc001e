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
