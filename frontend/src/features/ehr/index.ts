export { FhirActions } from "./components/fhir-actions";
