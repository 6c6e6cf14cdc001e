import { fmt, formatDate } from "@/lib/format";
import type { Patient } from "../api/patients";

const m = (v: number | null | undefined) => (v === null || v === undefined ? "–" : `${fmt(v, 2)} m`);

export function PatientProfile({ patient }: { patient: Patient }) {
  return (
    <section className="card" aria-labelledby="profile-title">
      <h2 id="profile-title">Profile</h2>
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
