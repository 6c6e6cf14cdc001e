import { formatDateTime } from "@/lib/format";

/** What an analysis ran with, as the server stores it in `AnalysisOut.parameters.body` (metres or null). */
interface BodyParameters {
  height_m?: unknown;
  shank_m?: unknown;
  thigh_m?: unknown;
}

const metres = (v: unknown) => (typeof v === "number" && Number.isFinite(v) ? `${String(v)} m` : undefined);

/**
 * The body size an analysis used, in words: the measured shank and thigh lengths, or the height the segment
 * lengths were estimated from (or the default height when none was known).
 */
export function bodyUsed(parameters: Record<string, unknown>): string {
  const body = (parameters["body"] ?? {}) as BodyParameters;
  const shank = metres(body.shank_m);
  const thigh = metres(body.thigh_m);
  if (shank && thigh) return `measured shank ${shank}, thigh ${thigh}`;
  const height = metres(body.height_m);
  return height ? `lengths from the height ${height}` : "no body size known (lengths from a default height)";
}

/**
 * When the analysis was queued and with which body size, so that two runs of one configuration (a re-analysis
 * after a change of body size) can be told apart on the visit page.
 */
export function analysisRun(analysis: { created_at: string; parameters: Record<string, unknown> }): string {
  return `run ${formatDateTime(analysis.created_at)} · ${bodyUsed(analysis.parameters)}`;
}
