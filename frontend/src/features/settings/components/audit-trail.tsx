import { useId, useState } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDateTime } from "@/lib/format";
import { AUDIT_CSV_URL, AUDIT_PAGE_SIZE, useAuditTrail, useVerifyAudit, type AuditVerification } from "../api/audit";

/** The chain check's answer in words. */
export function verificationText(v: AuditVerification): string {
  const entries = `${String(v.checked)} ${v.checked === 1 ? "entry" : "entries"}`;
  if (v.ok) return `The audit trail is intact: ${entries} checked, none changed or missing.`;
  const where = v.first_bad_id === null ? "" : ` from entry ${String(v.first_bad_id)} on`;
  return `The audit trail cannot be trusted${where}${v.reason ? ` (${v.reason})` : ""}: ${entries} checked. Keep the CSV export and tell your GaitLab administrator.`;
}

/**
 * The clinic's audit trail for admins: who did what, when, with what outcome (newest first, a page at a time),
 * the whole trail as CSV, and a check of its hash chain.
 */
export function AuditTrail() {
  const id = useId();
  const [offset, setOffset] = useState(0);
  const trail = useAuditTrail(offset);
  const verify = useVerifyAudit();
  const total = trail.data?.total ?? 0;
  const shown = trail.data?.items.length ?? 0;
  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Audit trail</h2>
      <p className="muted">
        Every sign-in, read and change of the clinic&apos;s data, by a user or an EHR client, with its outcome. Entries
        cannot be changed; the check below recomputes their hash chain.
      </p>
      <div className="toolbar">
        <a className="button button--secondary" href={AUDIT_CSV_URL} download>
          Download the whole trail (CSV)
        </a>
        <button
          type="button"
          className="button button--secondary"
          aria-disabled={verify.isPending}
          onClick={() => {
            if (!verify.isPending) verify.mutate();
          }}
        >
          {verify.isPending ? "Checking…" : "Check the trail is intact"}
        </button>
      </div>
      <div role="status">{verify.data && <p>{verificationText(verify.data)}</p>}</div>
      {verify.isError && <ErrorMessage error={verify.error} title="The audit trail could not be checked" />}
      {trail.isPending && <Spinner label="Loading the audit trail…" />}
      {trail.isError && <ErrorMessage error={trail.error} title="Could not load the audit trail" />}
      {trail.data && (
        <>
          <p>
            {total === 0
              ? "No entries yet."
              : `Entries ${String(offset + 1)}–${String(offset + shown)} of ${String(total)}, newest first.`}
          </p>
          {shown > 0 && (
            <div className="table-wrap">
              <table className="table table--compact">
                <caption className="visually-hidden">Audit trail, newest first</caption>
                <thead>
                  <tr>
                    <th scope="col">When</th>
                    <th scope="col">Who</th>
                    <th scope="col">Action</th>
                    <th scope="col">Request</th>
                    <th scope="col">Outcome</th>
                  </tr>
                </thead>
                <tbody>
                  {trail.data.items.map((e) => (
                    <tr key={e.id}>
                      <td>{formatDateTime(e.occurred_at)}</td>
                      <td>{e.actor_label ?? e.actor_type}</td>
                      <td>{e.action}</td>
                      <td>{e.resource}</td>
                      <td>
                        {e.outcome} ({String(e.status_code)})
                      </td>
                    </tr>
                  ))}
                </tbody>
              </table>
            </div>
          )}
          <div className="toolbar">
            <button
              type="button"
              className="button button--secondary"
              disabled={offset === 0}
              onClick={() => setOffset(Math.max(offset - AUDIT_PAGE_SIZE, 0))}
            >
              Newer
            </button>
            <button
              type="button"
              className="button button--secondary"
              disabled={offset + shown >= total}
              onClick={() => setOffset(offset + AUDIT_PAGE_SIZE)}
            >
              Older
            </button>
          </div>
        </>
      )}
    </section>
  );
}
