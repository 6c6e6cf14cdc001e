import { useVisitStatus, VISIT_STATUS_TEXT } from "../visit-status";

/** " · result" / " · no result yet: not analysed" … after a visit in the patient's visits list. */
export function VisitStatusNote({ visitId }: { visitId: string }) {
  const status = useVisitStatus(visitId);
  if (status === undefined) return null;
  return <span className={status === "result" ? undefined : "muted"}> · {VISIT_STATUS_TEXT[status]}</span>;
}
