import { useId, useState, type SyntheticEvent } from "react";
import { useNavigate } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { useCreatePatient, type PatientIn } from "../api/patients";

const NUMBER_FIELDS = [
  { key: "height_m", label: "Height (m)", min: 0.5, max: 2.5 },
  { key: "shank_left_m", label: "Left shank length, knee to ankle (m)", min: 0.1, max: 1 },
  { key: "shank_right_m", label: "Right shank length (m)", min: 0.1, max: 1 },
  { key: "thigh_left_m", label: "Left thigh length, hip to knee (m)", min: 0.1, max: 1 },
  { key: "thigh_right_m", label: "Right thigh length (m)", min: 0.1, max: 1 },
] as const;

type NumberKey = (typeof NUMBER_FIELDS)[number]["key"];

/** New patient: MRN, name, birth date, sex, body and segment lengths, diagnosis. */
export function CreatePatientForm() {
  const id = useId();
  const navigate = useNavigate();
  const create = useCreatePatient();
  const [text, setText] = useState({ mrn: "", name: "", birth_date: "", diagnosis: "" });
  const [sex, setSex] = useState<PatientIn["sex"]>("unknown");
  const [numbers, setNumbers] = useState<Record<NumberKey, string>>({
    height_m: "",
    shank_left_m: "",
    shank_right_m: "",
    thigh_left_m: "",
    thigh_right_m: "",
  });

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const body: PatientIn = { mrn: text.mrn.trim(), name: text.name.trim(), sex };
    if (text.birth_date) body.birth_date = text.birth_date;
    if (text.diagnosis.trim()) body.diagnosis = text.diagnosis.trim();
    for (const { key } of NUMBER_FIELDS) {
      if (numbers[key] !== "") body[key] = Number(numbers[key]);
    }
    create.mutate(body, { onSuccess: (p) => void navigate(`/patients/${p.id}`) });
  }

  return (
    <form className="card form" onSubmit={submit} aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>New patient</h2>
      <div className="form-grid">
        <div className="field">
          <label htmlFor={`${id}-mrn`}>Medical record number</label>
          <input
            id={`${id}-mrn`}
            required
            value={text.mrn}
            onChange={(e) => setText({ ...text, mrn: e.target.value })}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-name`}>Full name</label>
          <input
            id={`${id}-name`}
            required
            value={text.name}
            onChange={(e) => setText({ ...text, name: e.target.value })}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-birth`}>Date of birth</label>
          <input
            id={`${id}-birth`}
            type="date"
            value={text.birth_date}
            onChange={(e) => setText({ ...text, birth_date: e.target.value })}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-sex`}>Sex</label>
          <select id={`${id}-sex`} value={sex} onChange={(e) => setSex(e.target.value as PatientIn["sex"])}>
            <option value="unknown">unknown</option>
            <option value="female">female</option>
            <option value="male">male</option>
            <option value="other">other</option>
          </select>
        </div>
        {NUMBER_FIELDS.map((f) => (
          <div className="field" key={f.key}>
            <label htmlFor={`${id}-${f.key}`}>{f.label}</label>
            <input
              id={`${id}-${f.key}`}
              type="number"
              inputMode="decimal"
              step="0.01"
              min={f.min}
              max={f.max}
              value={numbers[f.key]}
              onChange={(e) => setNumbers({ ...numbers, [f.key]: e.target.value })}
            />
          </div>
        ))}
        <div className="field field--wide">
          <label htmlFor={`${id}-diagnosis`}>Diagnosis</label>
          <input
            id={`${id}-diagnosis`}
            value={text.diagnosis}
            onChange={(e) => setText({ ...text, diagnosis: e.target.value })}
          />
        </div>
      </div>
      <p className="muted">
        Without measured segment lengths, the analysis estimates them from the height (Winter&apos;s ratios).
      </p>
      {create.isError && <ErrorMessage error={create.error} title="The patient could not be saved" />}
      <button type="submit" className="button button--primary" disabled={create.isPending}>
        {create.isPending ? "Saving…" : "Create patient"}
      </button>
    </form>
  );
}
