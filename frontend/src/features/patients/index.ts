export { CreatePatientForm } from "./components/create-patient-form";
export { PatientList } from "./components/patient-list";
export { PatientProfile } from "./components/patient-profile";
export { TrendCharts } from "./components/trend-charts";
export { VisitsList } from "./components/visits";
export { usePatient, useVisit, type Patient, type Visit } from "./api/patients";
