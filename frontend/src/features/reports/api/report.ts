import { useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";

/** A table of the report, built by the back end (gaitlab.reports.tables): cells rounded and labelled. */
export interface ReportTable {
  columns: string[];
  rows: { analysis_id: string; cells: string[]; unreliable?: boolean; real_change?: boolean }[];
}

export interface Report {
  generated_at: string;
  generator: string;
  patient: Schemas["PatientOut"];
  visits: Schemas["VisitOut"][];
  trends: Schemas["TrendsOut"];
  /** The same tables as the server-rendered HTML report. */
  tables: {
    visits: ReportTable;
    changes: ReportTable;
    quality: ReportTable;
    /** Freezing of gait per visit analysed with the detector; its limits in words in `freezing_notes`. */
    freezing: ReportTable;
    freezing_notes: string[];
    shown: string;
    notes: string[];
  };
  /** Plotly figures of the charted metrics (the server report's charts), by metric. */
  figures: Record<string, unknown>;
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
