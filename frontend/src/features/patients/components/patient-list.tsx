import { useEffect, useId, useState } from "react";
import { Link } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDate } from "@/lib/format";
import { PAGE_SIZE, usePatients, type PatientListItem } from "../api/patients";
import { TrendArrow } from "./trend-arrow";

/** One row; last visit and trend come with the list (no request per row). */
function Row({ patient }: { patient: PatientListItem }) {
  return (
    <tr>
      <th scope="row">
        <Link to={`/patients/${patient.id}`}>{patient.name}</Link>
      </th>
      <td>{patient.mrn}</td>
      <td>{patient.last_visit_at ? formatDate(patient.last_visit_at) : <span className="muted">none</span>}</td>
      <td>
        <TrendArrow direction={patient.step_length_trend ?? "unknown"} />
      </td>
    </tr>
  );
}

/** Searchable, paginated list of the clinic's patients with last visit and step-length trend. */
export function PatientList() {
  const id = useId();
  const [input, setInput] = useState("");
  const [q, setQ] = useState("");
  const [offset, setOffset] = useState(0);
  useEffect(() => {
    const timer = setTimeout(() => {
      setQ(input.trim());
      setOffset(0);
    }, 250);
    return () => clearTimeout(timer);
  }, [input]);
  const patients = usePatients(q, offset);
  const total = patients.data?.total ?? 0;

  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <div className="toolbar">
        <h2 id={`${id}-title`}>Find a patient</h2>
        <Link className="button button--primary" to="/patients/new">
          New patient
        </Link>
      </div>
      <div className="field field--inline">
        <label htmlFor={`${id}-q`}>Search by name or MRN</label>
        <input id={`${id}-q`} type="search" value={input} onChange={(e) => setInput(e.target.value)} />
      </div>
      {patients.isPending && <Spinner label="Loading patients…" />}
      {patients.isError && <ErrorMessage error={patients.error} title="Could not load the patients" />}
      {patients.data && (
        <>
          <p role="status" aria-live="polite" className="muted">
            {total === 0 ? "No patients match." : `${String(total)} patient${total === 1 ? "" : "s"}`}
          </p>
          {patients.data.items.length > 0 && (
            <div className="table-wrap">
              <table className="table">
                <thead>
                  <tr>
                    <th scope="col">Name</th>
                    <th scope="col">MRN</th>
                    <th scope="col">Last visit</th>
                    <th scope="col">Step length trend</th>
                  </tr>
                </thead>
                <tbody>
                  {patients.data.items.map((p) => (
                    <Row key={p.id} patient={p} />
                  ))}
                </tbody>
              </table>
            </div>
          )}
          {total > PAGE_SIZE && (
            <nav className="pagination" aria-label="Pages of patients">
              <button
                type="button"
                className="button button--secondary"
                disabled={offset === 0}
                onClick={() => setOffset(Math.max(0, offset - PAGE_SIZE))}
              >
                Previous
              </button>
              <span>
                {offset + 1}–{Math.min(offset + PAGE_SIZE, total)} of {total}
              </span>
              <button
                type="button"
                className="button button--secondary"
                disabled={offset + PAGE_SIZE >= total}
                onClick={() => setOffset(offset + PAGE_SIZE)}
              >
                Next
              </button>
            </nav>
          )}
        </>
      )}
    </section>
  );
}
