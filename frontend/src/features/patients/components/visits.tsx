import { useId, useState, type ReactNode, type SyntheticEvent } from "react";
import { Link, useNavigate } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDateTime, localInputToIso, toLocalInput } from "@/lib/format";
import { testLabel, VISIT_TESTS } from "@/lib/visit-tests";
import { useCreateVisit, useVisits, type VisitIn } from "../api/patients";

/** Records a visit, then opens the upload wizard for it. */
export function NewVisitForm({ patientId }: { patientId: string }) {
  const id = useId();
  const navigate = useNavigate();
  const create = useCreateVisit(patientId);
  const [when, setWhen] = useState(() => toLocalInput(new Date()));
  const [test, setTest] = useState<VisitIn["test"]>("straight_walk");
  const [condition, setCondition] = useState("");
  // Trends compare visits only within one condition (its words, capitals aside: the server's trends.service
  // groups on the trimmed, case-folded text): offer the patient's earlier ones.
  const visits = useVisits(patientId);
  const spellings = new Map<string, string>(); // case-folded → the first spelling met (the newest visit's)
  for (const v of visits.data?.items ?? []) {
    const c = v.condition?.trim() ?? "";
    if (c && !spellings.has(c.toLowerCase())) spellings.set(c.toLowerCase(), c);
  }
  const earlier = [...spellings.values()];

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const body: VisitIn = { visit_at: localInputToIso(when), test };
    if (condition.trim()) body.condition = condition.trim();
    create.mutate(body, { onSuccess: (v) => void navigate(`/visits/${v.id}/upload`) });
  }

  return (
    <form className="form" onSubmit={submit} aria-labelledby={`${id}-title`}>
      <h3 id={`${id}-title`}>Record a visit and upload its recording</h3>
      <div className="form-grid">
        <div className="field">
          <label htmlFor={`${id}-when`}>Date and time</label>
          <input
            id={`${id}-when`}
            type="datetime-local"
            required
            value={when}
            onChange={(e) => setWhen(e.target.value)}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-test`}>Walking test</label>
          <select id={`${id}-test`} value={test} onChange={(e) => setTest(e.target.value as VisitIn["test"])}>
            {VISIT_TESTS.map((t) => (
              <option key={t.value} value={t.value}>
                {t.label}
              </option>
            ))}
          </select>
        </div>
        <div className="field">
          <label htmlFor={`${id}-condition`}>Condition (medication, DBS…)</label>
          <input
            id={`${id}-condition`}
            value={condition}
            list={earlier.length > 0 ? `${id}-conditions` : undefined}
            aria-describedby={`${id}-condition-hint`}
            onChange={(e) => setCondition(e.target.value)}
          />
          {earlier.length > 0 && (
            <datalist id={`${id}-conditions`}>
              {earlier.map((c) => (
                <option key={c} value={c} />
              ))}
            </datalist>
          )}
          <p id={`${id}-condition-hint`} className="muted">
            {earlier.length > 0
              ? `Trends compare a visit only with visits of the same condition (the same words, capitals aside): reuse one of this patient's (${earlier.join("; ")}).`
              : "Trends compare a visit only with visits of the same condition (the same words, capitals aside): use the same words at every visit."}
          </p>
        </div>
      </div>
      {create.isError && <ErrorMessage error={create.error} title="The visit could not be saved" />}
      <button type="submit" className="button button--primary" disabled={create.isPending}>
        {create.isPending ? "Saving…" : "Record visit and upload"}
      </button>
    </form>
  );
}

/** The patient's visits; `status` (from app/: the sessions feature) says after each which has a result. */
export function VisitsList({ patientId, status }: { patientId: string; status?: (visitId: string) => ReactNode }) {
  const visits = useVisits(patientId);
  return (
    <section className="card" aria-labelledby="visits-title">
      <h2 id="visits-title">Visits</h2>
      {visits.isPending && <Spinner label="Loading visits…" />}
      {visits.isError && <ErrorMessage error={visits.error} title="Could not load the visits" />}
      {visits.data?.items.length === 0 && <p className="muted">No visits yet.</p>}
      {visits.data && visits.data.items.length > 0 && (
        <ul className="list">
          {visits.data.items.map((v) => (
            <li key={v.id}>
              <Link to={`/visits/${v.id}`}>{formatDateTime(v.visit_at)}</Link> · {testLabel(v.test)}
              {v.condition ? ` · ${v.condition}` : ""}
              {status?.(v.id)}
            </li>
          ))}
        </ul>
      )}
      <NewVisitForm patientId={patientId} />
    </section>
  );
}
