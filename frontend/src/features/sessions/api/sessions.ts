import { keepPreviousData, useMutation, useQueries, useQuery, useQueryClient } from "@tanstack/react-query";
import { analysisStatusQuery } from "@/api/analysis-status";
import { api, unwrap, type Schemas } from "@/api/client";
import { queryKeys } from "@/api/query-keys";

export type Analysis = Schemas["AnalysisOut"];
export type Recording = Schemas["RecordingOut"];
export type AnalysisResult = Schemas["AnalysisResult"];
export type Step = Schemas["StepOut"];
export type SessionMetrics = Schemas["SessionMetricsOut"];
export type SidedSummary = Schemas["SidedSummaryOut"];
export type Summary = Schemas["SummaryOut"];
export type Comparison = Schemas["Comparison"];
export type ReanalysisIn = Schemas["ReanalysisIn"];
/** The start-analysis body; `confirm_other_patient` defaults to false (the API's default). */
export type AnalysisIn = Omit<Schemas["AnalysisIn"], "confirm_other_patient"> & { confirm_other_patient?: boolean };

const finished = (status: string | undefined) => status === "done" || status === "failed";

/** An analysis' status; polled every second while it is queued or running (not asked for while undefined). */
export function useAnalysis(analysisId: string | undefined) {
  return useQuery(analysisStatusQuery(analysisId));
}

/** The result document; asked for only once the analysis is done (otherwise the API answers 409). */
export function useResult(analysisId: string, done: boolean) {
  return useQuery({
    queryKey: queryKeys.analyses.result(analysisId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/analyses/{analysis_id}/result", { params: { path: { analysis_id: analysisId } }, signal })),
    enabled: done,
    staleTime: Infinity, // results are never overwritten
  });
}

export function useRecording(recordingId: string | undefined) {
  return useQuery({
    queryKey: queryKeys.recordings.detail(recordingId),
    queryFn: ({ signal }) =>
      unwrap(
        api.GET("/api/v1/recordings/{recording_id}", { params: { path: { recording_id: recordingId ?? "" } }, signal }),
      ),
    enabled: recordingId !== undefined,
  });
}

export function recordingAnalysesQuery(recordingId: string | undefined) {
  return {
    queryKey: queryKeys.recordings.analyses(recordingId),
    queryFn: ({ signal }: { signal: AbortSignal }) =>
      unwrap(
        api.GET("/api/v1/recordings/{recording_id}/analyses", {
          params: { path: { recording_id: recordingId ?? "" } },
          signal,
        }),
      ),
    enabled: recordingId !== undefined,
    refetchInterval: (query: { state: { data?: { items: Analysis[] } | undefined } }) =>
      query.state.data?.items.some((a) => !finished(a.status)) ? 1500 : false,
  };
}

/** Analyses of a recording (newest first); polled while one of them is still running, unless `poll` is false. */
export function useRecordingAnalyses(recordingId: string | undefined, { poll = true }: { poll?: boolean } = {}) {
  const query = recordingAnalysesQuery(recordingId);
  return useQuery(poll ? query : { ...query, refetchInterval: false });
}

/**
 * Whether the visit has a finished analysis (something to export): true / false once its recordings and their
 * analyses are known (the same queries as the visit page's list, so no extra request), undefined before.
 */
export function useVisitHasResult(visitId: string): boolean | undefined {
  const recordings = useVisitRecordings(visitId);
  const analyses = useQueries({
    queries: (recordings.data?.items ?? []).map((r) => recordingAnalysesQuery(r.id)),
  });
  if (recordings.data === undefined) return undefined;
  if (analyses.some((q) => q.data?.items.some((a) => a.status === "done"))) return true;
  return analyses.every((q) => q.data !== undefined) ? false : undefined;
}

/**
 * The side-by-side comparison. `doneIds` (the recording's finished analyses) is part of the key, so the table
 * is fetched again each time another analysis finishes; asked for once at least two are done.
 */
export function useComparison(recordingId: string | undefined, doneIds: readonly string[]) {
  return useQuery({
    queryKey: queryKeys.recordings.comparison(recordingId, doneIds),
    queryFn: ({ signal }) =>
      unwrap(
        api.GET("/api/v1/recordings/{recording_id}/comparison", {
          params: { path: { recording_id: recordingId ?? "" } },
          signal,
        }),
      ),
    enabled: doneIds.length > 1 && recordingId !== undefined,
    placeholderData: keepPreviousData, // keep the table while the next one loads
  });
}

/** Queues an analysis of the recording; the visit's recordings and the recording's analyses are read again. */
export function useStartAnalysis(recordingId: string | undefined) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: AnalysisIn) =>
      unwrap(
        api.POST("/api/v1/recordings/{recording_id}/analyses", {
          params: { path: { recording_id: recordingId ?? "" } },
          body: { confirm_other_patient: false, ...body },
        }),
      ),
    onSuccess: () => {
      void queryClient.invalidateQueries({ queryKey: queryKeys.recordings.detail(recordingId) });
    },
  });
}

export function useReanalyze(analysisId: string, recordingId: string | undefined) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: ReanalysisIn) =>
      unwrap(api.POST("/api/v1/analyses/{analysis_id}/reanalyze", { params: { path: { analysis_id: analysisId } }, body })),
    onSuccess: () => {
      void queryClient.invalidateQueries({ queryKey: queryKeys.recordings.detail(recordingId) });
    },
  });
}

export function useVisitRecordings(visitId: string) {
  return useQuery({
    queryKey: queryKeys.visits.recordings(visitId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/visits/{visit_id}/recordings", { params: { path: { visit_id: visitId } }, signal })),
  });
}
