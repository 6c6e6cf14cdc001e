import { queryOptions } from "@tanstack/react-query";
import { api, unwrap } from "./client";
import { queryKeys } from "./query-keys";

const finished = (status: string | undefined) => status === "done" || status === "failed";

/**
 * An analysis' status (`GET /analyses/{id}`), polled every `pollMs` until it is done or failed; not asked for
 * while `analysisId` is undefined. Shared here, not in a feature: the session page and the upload wizard
 * (features/sessions' `useAnalysis`) and the re-analysis progress of features/patients read it, and sessions
 * already imports patients, so patients could not import it from sessions without an import cycle.
 */
export function analysisStatusQuery(analysisId: string | undefined, pollMs = 1000) {
  return queryOptions({
    queryKey: queryKeys.analyses.status(analysisId),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/analyses/{analysis_id}", { params: { path: { analysis_id: analysisId ?? "" } }, signal })),
    enabled: analysisId !== undefined,
    refetchInterval: (query) => (finished(query.state.data?.status) ? false : pollMs),
  });
}
