export { SessionView } from "./components/session-view";
export { VisitRecordings } from "./components/visit-detail";
export { useResult, useVisitHasResult } from "./api/sessions";
export { VisitStatusNote } from "./components/visit-status";
