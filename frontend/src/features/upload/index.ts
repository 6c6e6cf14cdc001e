export { UploadWizard } from "./components/upload-wizard";
