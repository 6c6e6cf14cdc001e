import { useMutation } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";

export type PushOut = Schemas["PushOut"];

/** Where the FHIR R4 Bundles are read (the browser sends the session cookie with the download). */
export const patientFhirUrl = (patientId: string) => `/api/v1/patients/${encodeURIComponent(patientId)}/fhir`;
export const visitFhirUrl = (visitId: string) => `/api/v1/visits/${encodeURIComponent(visitId)}/fhir`;

/** Sends the patient's results to the clinic's EHR as one FHIR transaction (idempotent on the EHR's side). */
export function usePushToEhr(patientId: string) {
  return useMutation({
    mutationFn: () =>
      unwrap(api.POST("/api/v1/patients/{patient_id}/fhir/push", { params: { path: { patient_id: patientId } } })),
  });
}
