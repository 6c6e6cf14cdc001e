import { keepPreviousData, useMutation, useQuery } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { apiPath } from "@/api/paths";
import { queryKeys } from "@/api/query-keys";

export type AuditEvent = Schemas["AuditEventOut"];
export type AuditVerification = Schemas["AuditVerification"];

/** Entries per page of the audit card. */
export const AUDIT_PAGE_SIZE = 25;

/** The CSV export of the clinic's whole audit trail (admins; the session cookie goes with a plain link). */
export const AUDIT_CSV_URL = apiPath("/api/v1/audit/export.csv");

/** One page of the clinic's audit trail, newest first (admins only: the API answers 403 to anyone else). */
export function useAuditTrail(offset: number) {
  return useQuery({
    queryKey: queryKeys.settings.audit(offset),
    queryFn: ({ signal }) =>
      unwrap(api.GET("/api/v1/audit", { params: { query: { limit: AUDIT_PAGE_SIZE, offset } }, signal })),
    placeholderData: keepPreviousData,
  });
}

/** Recompute the audit trail's hash chain (on demand: it reads every entry). */
export function useVerifyAudit() {
  return useMutation({
    mutationFn: () => unwrap(api.GET("/api/v1/audit/verify")),
  });
}
