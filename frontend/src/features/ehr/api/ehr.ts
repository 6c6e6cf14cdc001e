import { useMutation, useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";
import { queryKeys } from "@/api/query-keys";

export type PushOut = Schemas["PushOut"];

/** Whose FHIR R4 Bundle to export: one visit's, or all of a patient's visits. */
export type FhirExport = { visitId: string } | { patientId: string };

const FHIR_ACCEPT = { Accept: "application/fhir+json" };

/** Reads the Bundle as bytes (the file is saved as the server sent it). */
function readBundle(of: FhirExport) {
  return "visitId" in of
    ? api.GET("/api/v1/visits/{visit_id}/fhir", {
        params: { path: { visit_id: of.visitId } },
        headers: FHIR_ACCEPT,
        parseAs: "blob",
      })
    : api.GET("/api/v1/patients/{patient_id}/fhir", {
        params: { path: { patient_id: of.patientId } },
        headers: FHIR_ACCEPT,
        parseAs: "blob",
      });
}

/** Whether the server has an EHR to send to (no address or secret): the push button is disabled with the
 * reason when it has none. Not asked for viewers, who are offered no FHIR actions. */
export function useEhrStatus(enabled: boolean) {
  return useQuery({
    queryKey: queryKeys.ehrStatus,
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
    mutationFn: async ({ of, filename }: { of: FhirExport; filename: string }) => {
      const { data, error, response } = await readBundle(of);
      // a body that is not the API's JSON error (a proxy's page) is not shown: the status says enough
      if (!response.ok) throw ApiError.fromResponse(response, typeof error === "string" ? null : error);
      if (data === undefined) throw new ApiError(response.status, "empty_response", "The server sent an empty response.");
      // the server names the file for filing (MRN, visit date); `filename` only when it does not
      const name = serverFilename(response.headers.get("Content-Disposition")) ?? filename;
      const href = URL.createObjectURL(data);
      const link = document.createElement("a");
      link.href = href;
      link.download = name;
      link.click();
      URL.revokeObjectURL(href);
      return { filename: name, bytes: data.size };
    },
  });
}
