import { useState } from "react";
import { useMe } from "@/features/auth";
import { fmtStored, formatDate } from "@/lib/format";
import type { Patient } from "../api/patients";
import { EditPatientForm } from "./edit-patient-form";
import { ReanalyseOffer } from "./reanalyse-notice";

// lengths as stored (to the millimetre): rounding 1.725 m to "1.73 m" would hide what was measured
const m = (v: number | null | undefined) => (v === null || v === undefined ? "–" : `${fmtStored(v)} m`);

/** The patient's profile; "Edit" turns it into the edit form, and a change of body size offers a re-analysis. */
export function PatientProfile({ patient }: { patient: Patient }) {
  const me = useMe();
  const canEdit = me.data !== undefined && me.data.role !== "viewer";
  const [editing, setEditing] = useState(false);
  const [offerReanalysis, setOfferReanalysis] = useState(false);
  if (editing) {
    return (
      <EditPatientForm
        patient={patient}
        onCancel={() => setEditing(false)}
        onSaved={(bodySizeChanged) => {
          setEditing(false);
          setOfferReanalysis(bodySizeChanged);
        }}
      />
    );
  }
  return (
    <section className="card" aria-labelledby="profile-title">
      <div className="toolbar">
        <h2 id="profile-title">Profile</h2>
        {canEdit && (
          <button type="button" className="button button--secondary" onClick={() => setEditing(true)}>
            Edit
          </button>
        )}
      </div>
      {offerReanalysis && <ReanalyseOffer patientId={patient.id} onDone={() => setOfferReanalysis(false)} />}
      <dl className="facts">
        <div>
          <dt>MRN</dt>
          <dd>{patient.mrn}</dd>
        </div>
        <div>
          <dt>Born</dt>
          <dd>{patient.birth_date ? formatDate(patient.birth_date) : "–"}</dd>
        </div>
        <div>
          <dt>Sex</dt>
          <dd>{patient.sex}</dd>
        </div>
        <div>
          <dt>Height</dt>
          <dd>{m(patient.height_m)}</dd>
        </div>
        <div>
          <dt>Shank left / right</dt>
          <dd>
            {m(patient.shank_left_m)} / {m(patient.shank_right_m)}
          </dd>
        </div>
        <div>
          <dt>Thigh left / right</dt>
          <dd>
            {m(patient.thigh_left_m)} / {m(patient.thigh_right_m)}
          </dd>
        </div>
        <div>
          <dt>Diagnosis</dt>
          <dd>{patient.diagnosis ?? "–"}</dd>
        </div>
      </dl>
    </section>
  );
}
