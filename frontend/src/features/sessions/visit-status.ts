/**
 * What a visit's recordings have given, in one phrase for the patient's visits list: a result, being analysed,
 * not analysed yet (or the last analysis failed), cannot be analysed (too few sensors), or no recording.
 */
import { useQueries } from "@tanstack/react-query";
import { recordingAnalysesQuery, useVisitRecordings, type Analysis } from "./api/sessions";
import { nextAnalysis } from "./next-analysis";

export type VisitStatus = "result" | "running" | "failed" | "not_analysed" | "cannot_analyse" | "no_recording";

export const VISIT_STATUS_TEXT: Record<VisitStatus, string> = {
  result: "result",
  running: "being analysed",
  failed: "no result: the analysis failed",
  not_analysed: "no result yet: not analysed",
  cannot_analyse: "no result: cannot be analysed (fewer than two sensors)",
  no_recording: "no recording yet",
};

/** The visit's status from its recordings and their analyses (newest first), or undefined before they are known. */
export function visitStatus(
  recordings: readonly { sensors: readonly { name: string; proposed_location: string | null }[] }[],
  analyses: readonly (readonly Pick<Analysis, "status" | "sensors" | "thigh" | "method" | "parameters">[] | undefined)[],
): VisitStatus | undefined {
  if (recordings.length === 0) return "no_recording";
  if (analyses.some((a) => a?.some((x) => x.status === "done"))) return "result";
  if (analyses.some((a) => a === undefined)) return undefined;
  if (analyses.some((a) => a?.some((x) => x.status === "queued" || x.status === "running"))) return "running";
  if (analyses.some((a) => a?.[0]?.status === "failed")) return "failed";
  const next = recordings.map((r, i) => nextAnalysis(r, analyses[i] ?? []));
  return next.every((n) => n?.kind === "too_few_sensors") ? "cannot_analyse" : "not_analysed";
}

/** `visitStatus` of one visit (the same queries as the visit page's list). */
export function useVisitStatus(visitId: string): VisitStatus | undefined {
  const recordings = useVisitRecordings(visitId);
  const analyses = useQueries({
    queries: (recordings.data?.items ?? []).map((r) => recordingAnalysesQuery(r.id)),
  });
  if (recordings.data === undefined) return undefined;
  return visitStatus(
    recordings.data.items,
    analyses.map((q) => q.data?.items),
  );
}
