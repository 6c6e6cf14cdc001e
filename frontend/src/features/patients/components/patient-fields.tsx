import type { ReactNode } from "react";
import { BODY_SIZE_FIELDS, type EditValues } from "../patient-edit";

const NUMBER_LABELS: Record<(typeof BODY_SIZE_FIELDS)[number], { label: string; min: number; max: number }> = {
  height_m: { label: "Height (m)", min: 0.5, max: 2.5 },
  shank_left_m: { label: "Left shank length, knee to ankle (m)", min: 0.1, max: 1 },
  shank_right_m: { label: "Right shank length (m)", min: 0.1, max: 1 },
  thigh_left_m: { label: "Left thigh length, hip to knee (m)", min: 0.1, max: 1 },
  thigh_right_m: { label: "Right thigh length (m)", min: 0.1, max: 1 },
};

/**
 * The patient's details as form fields (name, birth date, sex, height and segment lengths, diagnosis), shared
 * by the new-patient and edit forms; `before` renders first inside the grid (the new form's MRN).
 */
export function PatientFields({
  idPrefix,
  values,
  onChange,
  before,
}: {
  idPrefix: string;
  values: EditValues;
  onChange: (values: EditValues) => void;
  before?: ReactNode;
}) {
  const set = (key: keyof EditValues, value: string) => onChange({ ...values, [key]: value });
  return (
    <div className="form-grid">
      {before}
      <div className="field">
        <label htmlFor={`${idPrefix}-name`}>Full name</label>
        <input id={`${idPrefix}-name`} required value={values.name} onChange={(e) => set("name", e.target.value)} />
      </div>
      <div className="field">
        <label htmlFor={`${idPrefix}-birth`}>Date of birth</label>
        <input
          id={`${idPrefix}-birth`}
          type="date"
          value={values.birth_date}
          onChange={(e) => set("birth_date", e.target.value)}
        />
      </div>
      <div className="field">
        <label htmlFor={`${idPrefix}-sex`}>Sex</label>
        <select id={`${idPrefix}-sex`} value={values.sex} onChange={(e) => set("sex", e.target.value)}>
          <option value="unknown">unknown</option>
          <option value="female">female</option>
          <option value="male">male</option>
          <option value="other">other</option>
        </select>
      </div>
      {BODY_SIZE_FIELDS.map((key) => (
        <div className="field" key={key}>
          <label htmlFor={`${idPrefix}-${key}`}>{NUMBER_LABELS[key].label}</label>
          <input
            id={`${idPrefix}-${key}`}
            type="number"
            inputMode="decimal"
            step="any"
            min={NUMBER_LABELS[key].min}
            max={NUMBER_LABELS[key].max}
            value={values[key]}
            onChange={(e) => set(key, e.target.value)}
          />
        </div>
      ))}
      <div className="field field--wide">
        <label htmlFor={`${idPrefix}-diagnosis`}>Diagnosis</label>
        <input
          id={`${idPrefix}-diagnosis`}
          value={values.diagnosis}
          onChange={(e) => set("diagnosis", e.target.value)}
        />
      </div>
    </div>
  );
}
