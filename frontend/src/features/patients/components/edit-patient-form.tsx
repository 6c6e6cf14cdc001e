import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { type Patient, useUpdatePatient } from "../api/patients";
import { changesAnalysisBody, editValues, patientPatch, type EditValues } from "../patient-edit";
import { PatientFields } from "./patient-fields";

/** Edit a patient: name, birth date, sex, height, segment lengths, diagnosis (only what changed is sent). */
export function EditPatientForm({
  patient,
  onSaved,
  onCancel,
}: {
  patient: Patient;
  /** `bodySizeChanged`: what the analyses use of the body size changed (a re-analysis would differ). */
  onSaved: (bodySizeChanged: boolean) => void;
  onCancel: () => void;
}) {
  const id = useId();
  const update = useUpdatePatient(patient.id);
  const [values, setValues] = useState<EditValues>(() => editValues(patient));
  const patch = patientPatch(patient, values);
  const changed = Object.keys(patch).length > 0;

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    if (!changed) {
      onCancel();
      return;
    }
    update.mutate(patch, { onSuccess: () => onSaved(changesAnalysisBody(patient, patch)) });
  }

  return (
    <form className="card form" onSubmit={submit} aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Edit the patient</h2>
      <PatientFields idPrefix={id} values={values} onChange={setValues} />
      {update.isError && <ErrorMessage error={update.error} title="The changes could not be saved" />}
      <div className="toolbar">
        <button type="submit" className="button button--primary" disabled={update.isPending}>
          {update.isPending ? "Saving…" : "Save changes"}
        </button>
        <button type="button" className="button button--secondary" onClick={onCancel}>
          Cancel
        </button>
      </div>
    </form>
  );
}
