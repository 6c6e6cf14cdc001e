import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { type Patient, useReanalyzePatient, useUpdatePatient } from "../api/patients";
import { changesBodySize, editValues, patientPatch, type EditValues } from "../patient-edit";
import { PatientFields } from "./patient-fields";

/**
 * After a change of height or segment lengths: every earlier step length was computed with the old ones,
 * so offer to analyse the patient's recordings again (new analyses; the old results stay).
 */
export function ReanalyseOffer({ patientId, onDone }: { patientId: string; onDone: () => void }) {
  const reanalyze = useReanalyzePatient(patientId);
  const queued = reanalyze.data?.items.length;
  return (
    <div className="notice" role="status">
      {queued === undefined ? (
        <>
          <p>
            The height or a segment length changed: the step lengths of this patient&apos;s earlier visits were computed
            with the old values. Analyse their recordings again with the new ones? (The earlier results are kept.)
          </p>
          <div className="toolbar">
            <button
              type="button"
              className="button button--primary"
              disabled={reanalyze.isPending}
              onClick={() => reanalyze.mutate()}
            >
              {reanalyze.isPending ? "Queuing…" : "Re-analyse the visits"}
            </button>
            <button type="button" className="button button--secondary" onClick={onDone}>
              Not now
            </button>
          </div>
        </>
      ) : (
        <p>
          {queued === 0
            ? "No finished analysis to repeat: new analyses use the new values."
            : `${String(queued)} ${queued === 1 ? "analysis" : "analyses"} queued with the new body size; the trends update as they finish.`}{" "}
          <button type="button" className="button button--secondary" onClick={onDone}>
            Close
          </button>
        </p>
      )}
      {reanalyze.isError && <ErrorMessage error={reanalyze.error} title="The re-analysis could not be queued" />}
    </div>
  );
}

/** Edit a patient: name, birth date, sex, height, segment lengths, diagnosis (only what changed is sent). */
export function EditPatientForm({
  patient,
  onSaved,
  onCancel,
}: {
  patient: Patient;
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
    update.mutate(patch, { onSuccess: () => onSaved(changesBodySize(patch)) });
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
