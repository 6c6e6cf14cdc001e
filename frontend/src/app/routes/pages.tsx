import { useEffect } from "react";
import { Link, useParams } from "react-router";
import { Spinner } from "@/components/spinner";
import { ErrorMessage } from "@/components/error-message";
import { AuthenticatorSetup, SignInForm } from "@/features/auth";
import { FhirActions } from "@/features/ehr";
import {
  CreatePatientForm,
  PatientList,
  PatientProfile,
  TrendCharts,
  usePatient,
  useVisit,
  VisitsList,
} from "@/features/patients";
import { ReportView } from "@/features/reports";
import { SessionView, useVisitHasResult, VisitRecordings, VisitStatusNote } from "@/features/sessions";
import { SettingsView } from "@/features/settings";
import { UploadWizard } from "@/features/upload";
import { formatDateTime } from "@/lib/format";

function useTitle(title: string) {
  useEffect(() => {
    document.title = `${title} · GaitLab`;
  }, [title]);
}

function useParam(name: string): string {
  return useParams()[name] ?? "";
}

export function SignInRoute() {
  useTitle("Sign in");
  return (
    <div className="narrow">
      <h1>Sign in</h1>
      <SignInForm />
    </div>
  );
}

export function PatientsRoute() {
  useTitle("Patients");
  return (
    <>
      <h1>Patients</h1>
      <PatientList />
    </>
  );
}

export function NewPatientRoute() {
  useTitle("New patient");
  return (
    <>
      <h1>New patient</h1>
      <CreatePatientForm />
    </>
  );
}

export function PatientRoute() {
  const patientId = useParam("patientId");
  const patient = usePatient(patientId);
  useTitle(patient.data?.name ?? "Patient");
  if (patient.isPending) return <Spinner label="Loading the patient…" />;
  if (patient.isError) return <ErrorMessage error={patient.error} title="Could not load the patient" />;
  return (
    <div className="stack">
      <header className="page-head toolbar">
        <h1>{patient.data.name}</h1>
        <Link className="button button--secondary" to={`/patients/${patientId}/report`}>
          Report
        </Link>
      </header>
      <div className="two-col">
        <PatientProfile patient={patient.data} />
        <VisitsList patientId={patientId} status={(visitId) => <VisitStatusNote visitId={visitId} />} />
      </div>
      <TrendCharts patientId={patientId} />
      <FhirActions patientId={patientId} />
    </div>
  );
}

export function ReportRoute() {
  useTitle("Report");
  return <ReportView patientId={useParam("patientId")} />;
}

/** The visit's date as the title; its test, condition and a link to the patient, by name, under it. */
export function VisitHeader({ visitId, suffix }: { visitId: string; suffix?: string }) {
  const visit = useVisit(visitId);
  const patient = usePatient(visit.data?.patient_id ?? "", visit.data !== undefined);
  if (visit.isError) return <ErrorMessage error={visit.error} title="Could not load the visit" />;
  return (
    <header className="page-head">
      <h1>
        {suffix ? `${suffix} · ` : ""}Visit {visit.data ? formatDateTime(visit.data.visit_at) : ""}
      </h1>
      {visit.data && (
        <p className="muted">
          {visit.data.test.replaceAll("_", " ")}
          {visit.data.condition ? ` · ${visit.data.condition}` : ""} ·{" "}
          <Link to={`/patients/${visit.data.patient_id}`}>
            {patient.data ? `${patient.data.name} (MRN ${patient.data.mrn})` : "the patient"}
          </Link>
        </p>
      )}
    </header>
  );
}

export function VisitFhir({ visitId }: { visitId: string }) {
  const visit = useVisit(visitId);
  const hasResult = useVisitHasResult(visitId);
  return visit.data ? (
    <FhirActions patientId={visit.data.patient_id} visitId={visitId} exportable={hasResult !== false} />
  ) : null;
}

export function VisitRoute() {
  useTitle("Visit");
  const visitId = useParam("visitId");
  return (
    <div className="stack">
      <VisitHeader visitId={visitId} />
      <VisitRecordings visitId={visitId} />
      <VisitFhir visitId={visitId} />
    </div>
  );
}

export function UploadRoute() {
  useTitle("Upload a recording");
  const visitId = useParam("visitId");
  return (
    <div className="stack">
      <VisitHeader visitId={visitId} suffix="Upload" />
      <UploadWizard visitId={visitId} />
    </div>
  );
}

export function SessionRoute() {
  return <SessionView key={useParam("analysisId")} analysisId={useParam("analysisId")} />;
}

export function SettingsRoute() {
  useTitle("Clinic settings");
  return (
    <>
      <h1>Clinic settings</h1>
      <SettingsView />
    </>
  );
}

export function AuthenticatorRoute() {
  useTitle("Authenticator app");
  return (
    <div className="narrow">
      <h1>Authenticator app</h1>
      <AuthenticatorSetup />
    </div>
  );
}
