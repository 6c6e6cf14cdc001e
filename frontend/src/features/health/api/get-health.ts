import { queryOptions, useQuery } from "@tanstack/react-query";
import { api, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";
import { queryKeys } from "@/api/query-keys";

export type HealthOut = Schemas["HealthOut"];

/** Runtime check for a HealthOut body (used for the 503 "degraded" answer). */
export function isHealthOut(value: unknown): value is HealthOut {
  if (typeof value !== "object" || value === null) return false;
  const record = value as Record<string, unknown>;
  const database = record["database"];
  return (
    (record["status"] === "ok" || record["status"] === "degraded") &&
    typeof record["version"] === "string" &&
    typeof database === "object" &&
    database !== null &&
    typeof (database as Record<string, unknown>)["reachable"] === "boolean"
  );
}

/**
 * GET /api/health. The back end answers 200 when healthy and 503 with the same
 * HealthOut body when degraded (database unreachable or not fully migrated):
 * that is a status to display, not a failure. Anything else that is not 2xx
 * (e.g. a 503 with the `{"error", "detail"}` shape from a proxy) throws ApiError.
 */
export async function getHealth(signal?: AbortSignal): Promise<HealthOut> {
  const { data, error, response } = await api.GET("/api/health", signal ? { signal } : {});
  if (data !== undefined) return data;
  if (response.status === 503 && isHealthOut(error)) return error;
  throw ApiError.fromResponse(response, error);
}

export const healthQueryOptions = queryOptions({
  queryKey: queryKeys.health,
  queryFn: ({ signal }) => getHealth(signal),
  refetchInterval: 60_000,
});

export function useHealth() {
  return useQuery(healthQueryOptions);
}
