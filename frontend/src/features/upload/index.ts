export { UploadWizard } from "./components/upload-wizard";
export { useStartAnalysis, useVisit } from "./api/upload";
