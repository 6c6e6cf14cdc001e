import { useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { queryKeys } from "@/api/query-keys";

/** The patient's report: the same tables as the server-rendered HTML report, and its Plotly figures. */
export type Report = Schemas["ReportOut"];
/** A table of the report, built by the back end (gaitlab.reports.tables): cells rounded and labelled. */
export type ReportTable = Schemas["ReportTableOut"];

export function useReport(patientId: string) {
  return useQuery({
    queryKey: queryKeys.patients.report(patientId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/patients/{patient_id}/report", { params: { path: { patient_id: patientId } }, signal })),
  });
}
