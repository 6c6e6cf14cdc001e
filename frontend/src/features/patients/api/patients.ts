import { keepPreviousData, queryOptions, useMutation, useQueries, useQuery, useQueryClient } from "@tanstack/react-query";
import { useEffect } from "react";
import { analysisStatusQuery } from "@/api/analysis-status";
import { api, unwrap, type Schemas } from "@/api/client";
import { queryKeys } from "@/api/query-keys";

export type Patient = Schemas["PatientOut"];
/** A patient of the list, with their last visit and step-length trend. */
export type PatientListItem = Schemas["PatientListItem"];
export type PatientIn = Schemas["PatientIn"];
export type Visit = Schemas["VisitOut"];
export type VisitIn = Schemas["VisitIn"];
export type { MetricTrend, TrendAnalysis, TrendPoint, TrendSeries, TrendsOut } from "@/lib/trends";

export const PAGE_SIZE = 20;

/**
 * A page of the patient list. The search text (names, MRNs) goes in a POST body, never in the URL, so it
 * stays out of access logs and browser history; without one, the plain `GET /patients` pages the list.
 */
export function usePatients(q: string, offset: number) {
  const search = q.trim();
  return useQuery({
    queryKey: queryKeys.patients.list(search, offset),
    queryFn: ({ signal }) =>
      unwrap(
        search
          ? api.POST("/api/v1/patients/search", {
              body: { q: search, page: Math.floor(offset / PAGE_SIZE) + 1, page_size: PAGE_SIZE },
              signal,
            })
          : api.GET("/api/v1/patients", { params: { query: { limit: PAGE_SIZE, offset } }, signal }),
      ),
    placeholderData: keepPreviousData,
  });
}

export const patientQueryOptions = (patientId: string) =>
  queryOptions({
    queryKey: queryKeys.patients.detail(patientId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/patients/{patient_id}", { params: { path: { patient_id: patientId } }, signal })),
  });

export function usePatient(patientId: string, enabled = true) {
  return useQuery({ ...patientQueryOptions(patientId), enabled });
}

export function useVisits(patientId: string) {
  return useQuery({
    queryKey: queryKeys.patients.visits(patientId),
    queryFn: ({ signal }) =>
      unwrap(
        api.GET("/api/v1/patients/{patient_id}/visits", { params: { path: { patient_id: patientId } }, signal }),
      ),
  });
}

/** Trends of a patient; `metrics` narrows the answer (the list page asks for step length only). */
export function useTrends(patientId: string, metrics?: string[]) {
  return useQuery({
    queryKey: queryKeys.patients.trends(patientId, metrics),
    queryFn: ({ signal }) =>
      unwrap(
        api.GET("/api/v1/patients/{patient_id}/trends", {
          params: { path: { patient_id: patientId }, query: metrics ? { metric: metrics } : {} },
          signal,
        }),
      ),
  });
}

export function useCreatePatient() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: PatientIn) => unwrap(api.POST("/api/v1/patients", { body })),
    onSuccess: (patient) => {
      queryClient.setQueryData(queryKeys.patients.detail(patient.id), patient);
      void queryClient.invalidateQueries({ queryKey: queryKeys.patients.lists });
    },
  });
}

/** One visit (`GET /visits/{id}`): its patient, date, test and condition. */
export function useVisit(visitId: string, enabled = true) {
  return useQuery({
    queryKey: queryKeys.visits.detail(visitId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/visits/{visit_id}", { params: { path: { visit_id: visitId } }, signal })),
    enabled,
  });
}

export function useCreateVisit(patientId: string) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: VisitIn) =>
      unwrap(api.POST("/api/v1/patients/{patient_id}/visits", { params: { path: { patient_id: patientId } }, body })),
    onSuccess: () => {
      void queryClient.invalidateQueries({ queryKey: queryKeys.patients.visits(patientId) });
    },
  });
}

export function useUpdatePatient(patientId: string) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: Schemas["PatientPatch"]) =>
      unwrap(api.PATCH("/api/v1/patients/{patient_id}", { params: { path: { patient_id: patientId } }, body })),
    onSuccess: (patient) => {
      queryClient.setQueryData(queryKeys.patients.detail(patient.id), patient);
      void queryClient.invalidateQueries({ queryKey: queryKeys.patients.lists });
    },
  });
}

/** Queues every finished analysis of the patient's recordings again (after a change of body size). */
/**
 * How far the queued analyses are (polled every 2 s until each is done or failed), so the notice moves while
 * they run; each one finishing refreshes the patient's trends.
 */
export function useQueuedProgress(patientId: string, analysisIds: readonly string[]) {
  const queryClient = useQueryClient();
  const statuses = useQueries({
    queries: analysisIds.map((id) => analysisStatusQuery(id, 2000)),
  });
  const done = statuses.filter((q) => q.data?.status === "done").length;
  const failed = statuses.filter((q) => q.data?.status === "failed").length;
  const finished = done + failed;
  useEffect(() => {
    if (finished > 0) void queryClient.invalidateQueries({ queryKey: queryKeys.patients.detail(patientId) });
  }, [finished, patientId, queryClient]);
  return { done, failed, total: analysisIds.length };
}

export function useReanalyzePatient(patientId: string) {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: () =>
      unwrap(api.POST("/api/v1/patients/{patient_id}/reanalyze", { params: { path: { patient_id: patientId } } })),
    onSuccess: () => {
      void queryClient.invalidateQueries({ queryKey: queryKeys.patients.detail(patientId) });
      void queryClient.invalidateQueries({ queryKey: queryKeys.recordings.all });
    },
  });
}
