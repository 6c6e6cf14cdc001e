import { useMutation, useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";

export type PushOut = Schemas["PushOut"];

/** Where the FHIR R4 Bundles are read (the browser sends the session cookie with the download). */
export const patientFhirUrl = (patientId: string) => `/api/v1/patients/${encodeURIComponent(patientId)}/fhir`;
export const visitFhirUrl = (visitId: string) => `/api/v1/visits/${encodeURIComponent(visitId)}/fhir`;

/** Whether the server has an EHR to send to (no address or secret): the push button is disabled with the
 * reason when it has none. Not asked for viewers, who are offered no FHIR actions. */
export function useEhrStatus(enabled: boolean) {
  return useQuery({
    queryKey: ["ehr", "status"],
    queryFn: () => unwrap(api.GET("/api/v1/ehr/status")),
    enabled,
    staleTime: 5 * 60_000,
  });
}

/** Sends the patient's results to the clinic's EHR as one FHIR transaction (idempotent on the EHR's side). */
export function usePushToEhr(patientId: string) {
  return useMutation({
    mutationFn: () =>
      unwrap(api.POST("/api/v1/patients/{patient_id}/fhir/push", { params: { path: { patient_id: patientId } } })),
  });
}

/** The file name the server gives a download (Content-Disposition `filename*`, RFC 8187, else `filename`). */
export function serverFilename(header: string | null): string | undefined {
  if (!header) return undefined;
  const extended = /filename\*=UTF-8''([^;]+)/i.exec(header);
  if (extended?.[1]) {
    try {
      return decodeURIComponent(extended[1]);
    } catch {
      // malformed percent-encoding: fall back to the plain name
    }
  }
  return /filename="([^"]+)"/i.exec(header)?.[1];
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
      // the server names the file for filing (MRN, visit date); `filename` only when it does not
      const name = serverFilename(response.headers.get("Content-Disposition")) ?? filename;
      const blob = await response.blob();
      const href = URL.createObjectURL(blob);
      const link = document.createElement("a");
      link.href = href;
      link.download = name;
      link.click();
      URL.revokeObjectURL(href);
      return { filename: name, bytes: blob.size };
    },
  });
}
