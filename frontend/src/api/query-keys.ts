/**
 * Every TanStack Query cache key of the app, in one factory used by the queries and by the invalidations.
 * Keys are hierarchical: invalidating a prefix (`queryKeys.patients.detail(id)`) refreshes everything under it
 * (the patient's visits, trends and report); `all` is the root of a resource.
 */
export const queryKeys = {
  me: ["auth", "me"] as const,
  health: ["health"] as const,
  ehrStatus: ["ehr", "status"] as const,
  patients: {
    all: ["patients"] as const,
    lists: ["patients", "list"] as const,
    list: (q: string, offset: number) => ["patients", "list", { q, offset }] as const,
    detail: (patientId: string) => ["patients", patientId] as const,
    visits: (patientId: string) => ["patients", patientId, "visits"] as const,
    /** `metrics`: the metrics asked for (undefined: all). */
    trends: (patientId: string, metrics?: readonly string[]) =>
      ["patients", patientId, "trends", metrics ?? "all"] as const,
    report: (patientId: string) => ["patients", patientId, "report"] as const,
  },
  visits: {
    detail: (visitId: string) => ["visits", visitId] as const,
    recordings: (visitId: string) => ["visits", visitId, "recordings"] as const,
  },
  recordings: {
    all: ["recordings"] as const,
    detail: (recordingId: string | undefined) => ["recordings", recordingId] as const,
    analyses: (recordingId: string | undefined) => ["recordings", recordingId, "analyses"] as const,
    /** `doneIds`: the recording's finished analyses (the table is read again when another one finishes). */
    comparison: (recordingId: string | undefined, doneIds: readonly string[]) =>
      ["recordings", recordingId, "comparison", [...doneIds].sort().join(",")] as const,
  },
  analyses: {
    status: (analysisId: string | undefined) => ["analyses", analysisId, "status"] as const,
    result: (analysisId: string) => ["analyses", analysisId, "result"] as const,
  },
  settings: {
    sensors: ["settings", "sensors"] as const,
    columnTemplates: ["settings", "column-templates"] as const,
    trends: ["settings", "trends"] as const,
    audit: (offset: number) => ["settings", "audit", offset] as const,
    users: ["settings", "users"] as const,
    apiClients: ["settings", "api-clients"] as const,
  },
} as const;

/** Keys of the mutations whose variables or data hold a secret, removed from the mutation cache after use. */
export const mutationKeys = {
  /** The authenticator set-up (password, codes, the new secret). */
  totp: ["auth", "totp"] as const,
  /** A new user's first password and a new EHR client's secret. */
  accessSecrets: ["settings", "access-secrets"] as const,
} as const;
