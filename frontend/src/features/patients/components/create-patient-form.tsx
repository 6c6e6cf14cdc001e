import { useId, useState, type SyntheticEvent } from "react";
import { useNavigate } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { useCreatePatient, type PatientIn } from "../api/patients";
import { BODY_SIZE_FIELDS, type EditValues } from "../patient-edit";
import { PatientFields } from "./patient-fields";

/** New patient: MRN, name, birth date, sex, body and segment lengths, diagnosis. */
export function CreatePatientForm() {
  const id = useId();
  const navigate = useNavigate();
  const create = useCreatePatient();
  const [mrn, setMrn] = useState("");
  const [values, setValues] = useState<EditValues>({
    name: "",
    birth_date: "",
    diagnosis: "",
    sex: "unknown",
    height_m: "",
    shank_left_m: "",
    shank_right_m: "",
    thigh_left_m: "",
    thigh_right_m: "",
  });

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const body: PatientIn = { mrn: mrn.trim(), name: values.name.trim(), sex: values.sex };
    if (values.birth_date) body.birth_date = values.birth_date;
    if (values.diagnosis.trim()) body.diagnosis = values.diagnosis.trim();
    for (const key of BODY_SIZE_FIELDS) {
      if (values[key].trim() !== "") body[key] = Number(values[key]);
    }
    create.mutate(body, { onSuccess: (p) => void navigate(`/patients/${p.id}`) });
  }

  return (
    <form className="card form" onSubmit={submit} aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>New patient</h2>
      <PatientFields
        idPrefix={id}
        values={values}
        onChange={setValues}
        before={
          <div className="field">
            <label htmlFor={`${id}-mrn`}>Medical record number</label>
            <input id={`${id}-mrn`} required value={mrn} onChange={(e) => setMrn(e.target.value)} />
          </div>
        }
      />
      <p className="muted">
        Without measured shank and thigh lengths (both), the analysis estimates the segment lengths from the height (Winter&apos;s ratios); a segment's left and right lengths are averaged.
      </p>
      {create.isError && <ErrorMessage error={create.error} title="The patient could not be saved" />}
      <button type="submit" className="button button--primary" disabled={create.isPending}>
        {create.isPending ? "Saving…" : "Create patient"}
      </button>
    </form>
  );
}
