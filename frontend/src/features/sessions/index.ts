export { SessionView } from "./components/session-view";
export { VisitRecordings } from "./components/visit-detail";
export {
  useAnalysis,
  useRecording,
  useRecordingAnalyses,
  useResult,
  useStartAnalysis,
  useVisitHasResult,
  type AnalysisIn,
} from "./api/sessions";
export { VisitStatusNote } from "./components/visit-status";
