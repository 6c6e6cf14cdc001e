export { UploadWizard } from "./components/upload-wizard";
export { useVisit } from "./api/upload";
