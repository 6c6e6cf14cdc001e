import { useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";

export interface Report {
  generated_at: string;
  generator: string;
  patient: Schemas["PatientOut"];
  visits: Schemas["VisitOut"][];
  trends: Schemas["TrendsOut"];
}

export function useReport(patientId: string) {
  return useQuery({
    queryKey: ["patients", patientId, "report"] as const,
    queryFn: async ({ signal }) =>
      (await unwrap(
        api.GET("/api/v1/patients/{patient_id}/report", { params: { path: { patient_id: patientId } }, signal }),
      )) as unknown as Report,
  });
}
