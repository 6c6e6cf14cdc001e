export { SessionView } from "./components/session-view";
export { VisitRecordings } from "./components/visit-detail";
