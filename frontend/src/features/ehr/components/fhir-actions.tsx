import { useId } from "react";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { useMe } from "@/features/auth";
import { useEhrStatus, useFhirDownload, usePushToEhr } from "../api/ehr";

/** "N entries sent, M new": what the EHR answered. */
export function pushSummary(out: { fhir_base_url: string; entries: number; created: number }): string {
  const created = out.created === 0 ? "none new (it had them already)" : `${String(out.created)} new`;
  return `Sent to ${out.fhir_base_url}: ${String(out.entries)} entries, ${created}.`;
}

/** The server has no EHR to send to (503 ehr_not_configured from the push: no EHR_FHIR_BASE_URL); a busy
 * database's 503 is service_unavailable and gets no hint. */
function noEhr(error: unknown): boolean {
  return error instanceof ApiError && error.status === 503 && error.code === "ehr_not_configured";
}

const NO_EHR_HINT =
  "No EHR is connected to this GaitLab yet: ask your GaitLab administrator to connect it (the server's EHR " +
  "address, docs/ehr.md). Until then, export the FHIR file above and give it to the EHR team, or let the EHR " +
  "read the results with an EHR client registered in Settings.";

/**
 * FHIR export and "send to EHR" for admins and clinicians: download the visit's (or the patient's) FHIR R4
 * Bundle, or push the patient's results to the EHR as one transaction (docs/ehr.md).
 */
export function FhirActions({
  patientId,
  visitId,
  exportable = true,
}: {
  patientId: string;
  visitId?: string | undefined;
  /** False: the visit has no finished analysis, so there is nothing to export yet (the server answers 409). */
  exportable?: boolean | undefined;
}) {
  const id = useId();
  const me = useMe();
  const push = usePushToEhr(patientId);
  const download = useFhirDownload();
  const status = useEhrStatus(me.data !== undefined && me.data.role !== "viewer");
  if (me.data === undefined || me.data.role === "viewer") return null;
  // known to have no EHR: the button says why it cannot be used rather than failing after the click
  const noTarget = status.data?.configured === false;
  const file = visitId ? `gaitlab-visit-${visitId}.fhir.json` : `gaitlab-patient-${patientId}.fhir.json`;
  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Electronic health record (FHIR)</h2>
      <div className="toolbar">
        <button
          type="button"
          className="button button--secondary"
          disabled={download.isPending || !exportable}
          aria-describedby={exportable ? undefined : `${id}-nothing`}
          onClick={() =>
            download.mutate({ of: visitId ? { visitId } : { patientId }, filename: file })
          }
        >
          {visitId ? "Export this visit (FHIR)" : "Export all visits (FHIR)"}
        </button>
        <button
          type="button"
          className="button button--primary"
          disabled={push.isPending || noTarget}
          aria-describedby={noTarget ? `${id}-no-ehr` : undefined}
          onClick={() => push.mutate()}
        >
          {push.isPending ? "Sending…" : "Send the patient's results to the EHR"}
        </button>
      </div>
      {noTarget && (
        <p id={`${id}-no-ehr`} className="notice">
          {NO_EHR_HINT}
        </p>
      )}
      {!exportable && (
        <p id={`${id}-nothing`} className="notice">
          Nothing to export from this visit yet: it has no finished analysis. The export is possible once a
          recording of the visit is analysed.
        </p>
      )}
      <p className="muted">
        The export is a FHIR R4 Bundle (JSON) of the analysed {visitId ? "visit" : "visits"}. Sending again is safe:
        results the EHR already has are not created twice.
      </p>
      {download.isSuccess && (
        <p role="status">
          Saved {download.data.filename} ({String(Math.ceil(download.data.bytes / 1024))} KB).
        </p>
      )}
      {download.isError && <ErrorMessage error={download.error} title="The FHIR export could not be made" />}
      {push.isSuccess && <p role="status">{pushSummary(push.data)}</p>}
      {push.isError && (
        <ErrorMessage
          error={push.error}
          title="The results could not be sent to the EHR"
          hint={noEhr(push.error) ? NO_EHR_HINT : undefined}
        />
      )}
    </section>
  );
}
