import { useEffect, useRef, type ReactNode } from "react";
import { BODY_SIZE_FIELDS, unusedSegmentLengths, type EditValues } from "../patient-edit";

type BodySizeField = (typeof BODY_SIZE_FIELDS)[number];

const NUMBER_LABELS: Record<BodySizeField, { label: string; min: number; max: number; example: string }> = {
  height_m: { label: "Height (m)", min: 0.5, max: 2.5, example: "1.72" },
  shank_left_m: { label: "Left shank length, knee to ankle (m)", min: 0.1, max: 1, example: "0.42" },
  shank_right_m: { label: "Right shank length (m)", min: 0.1, max: 1, example: "0.42" },
  thigh_left_m: { label: "Left thigh length, hip to knee (m)", min: 0.1, max: 1, example: "0.45" },
  thigh_right_m: { label: "Right thigh length (m)", min: 0.1, max: 1, example: "0.45" },
};

/**
 * The value in metres a length typed in centimetres stands for (172 → 1.72), when it is above the field's
 * maximum and a hundredth of it is within the field's range; undefined otherwise.
 */
export function metresFromCentimetres(text: string, min: number, max: number): number | undefined {
  const value = Number(text);
  if (text.trim() === "" || !Number.isFinite(value) || value <= max) return undefined;
  const metres = Math.round(value * 10) / 1000; // to the millimetre
  return metres >= min && metres <= max ? metres : undefined;
}

/** A length field in metres: says so with an example, and offers the metres for a value typed in centimetres. */
function LengthField({
  id,
  field,
  value,
  onChange,
}: {
  id: string;
  field: BodySizeField;
  value: string;
  onChange: (value: string) => void;
}) {
  const { label, min, max, example } = NUMBER_LABELS[field];
  const input = useRef<HTMLInputElement>(null);
  const metres = metresFromCentimetres(value, min, max);
  const number = Number(value);
  const outOfRange = value.trim() !== "" && Number.isFinite(number) && (number < min || number > max);
  // the browser's own "must be less than or equal to 2.5" does not say the unit
  useEffect(() => {
    const guess = metres !== undefined ? ` (did you mean ${String(metres)} m?)` : "";
    input.current?.setCustomValidity(outOfRange ? `Type the length in metres, e.g. ${example}${guess}.` : "");
  }, [outOfRange, example, metres]);
  return (
    <div className="field">
      <label htmlFor={id}>{label}</label>
      <input
        ref={input}
        id={id}
        type="number"
        inputMode="decimal"
        step="any"
        min={min}
        max={max}
        value={value}
        aria-describedby={`${id}-hint`}
        aria-invalid={outOfRange}
        onChange={(e) => onChange(e.target.value)}
      />
      <p id={`${id}-hint`} className="muted" aria-live="polite">
        {metres !== undefined ? (
          <>
            In metres: did you mean {String(metres)} m?{" "}
            <button type="button" className="button button--secondary" onClick={() => onChange(String(metres))}>
              Use {String(metres)} m
            </button>
          </>
        ) : outOfRange ? (
          `In metres, between ${String(min)} and ${String(max)}, e.g. ${example}.`
        ) : (
          `In metres, e.g. ${example}.`
        )}
      </p>
    </div>
  );
}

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
  const unused = unusedSegmentLengths(values);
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
        <LengthField
          key={key}
          id={`${idPrefix}-${key}`}
          field={key}
          value={values[key]}
          onChange={(value) => set(key, value)}
        />
      ))}
      <p className={unused === undefined ? "visually-hidden" : "notice field--wide"} role="status">
        {unused}
      </p>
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
