import { useMutation } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";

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

/**
 * Reads a FHIR Bundle and saves it as a file (a link would save the API's JSON error as the file when the
 * visit has no finished analysis yet: 409). Errors become ApiError with the API's `detail`.
 */
export function useFhirDownload() {
  return useMutation({
    mutationFn: async ({ url, filename }: { url: string; filename: string }) => {
      const response = await globalThis.fetch(url, { headers: { Accept: "application/fhir+json" } });
      if (!response.ok) {
        let body: unknown = null;
        try {
          body = await response.json();
        } catch {
          // not JSON: the status says enough
        }
        throw ApiError.fromResponse(response, body);
      }
      const blob = await response.blob();
      const href = URL.createObjectURL(blob);
      const link = document.createElement("a");
      link.href = href;
      link.download = filename;
      link.click();
      URL.revokeObjectURL(href);
      return { filename, bytes: blob.size };
    },
  });
}
