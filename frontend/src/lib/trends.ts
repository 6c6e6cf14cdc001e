/** The rules of a patient's trends (visits, values and their margins, MCIDs), shared by the patient page and the report. */
import type { Schemas } from "@/api/client";

export type TrendsOut = Schemas["TrendsOut"];
export type MetricTrend = Schemas["MetricTrend"];
export type TrendSeries = Schemas["TrendSeries"];
export type TrendPoint = Schemas["TrendPoint"];
/** What one visit's values rest on: steps used of found, exclusion reasons, data-quality warnings. */
export type TrendAnalysis = Schemas["TrendAnalysis"];

/** visit_id → when the visit took place: the points refer to the trends' `visits` list by id. */
export function visitDates(trends: Pick<TrendsOut, "visits">): ReadonlyMap<string, string> {
  return new Map(trends.visits.map((v) => [v.visit_id, v.visit_at]));
}

/** analysis_id → what that visit's values rest on (the points refer to the trends' `analyses` by id). */
export function analysisIndex(trends: Pick<TrendsOut, "analyses">): ReadonlyMap<string, TrendAnalysis> {
  return new Map(trends.analyses.map((a) => [a.analysis_id, a]));
}

/** True when the change reaches the MCID *and* exceeds its 95 % margin: a real change, not noise. */
export function isRealChange(point: Pick<TrendPoint, "real_change">): boolean {
  return point.real_change === true;
}

/** "35 of 116 steps used (71 turning, 10 first step of a walk)"; the two most frequent reasons. */
export function stepsUsedLabel(a: TrendAnalysis | undefined, top = 2): string {
  if (a?.n_steps_used == null || a.n_steps_found === null) return "";
  const reasons = a.exclusions.slice(0, top).map((e) => `${String(e.count)} ${e.label}`);
  return `${String(a.n_steps_used)} of ${String(a.n_steps_found)} steps used${reasons.length ? ` (${reasons.join(", ")})` : ""}`;
}

/** The 95 % margin of a visit's value (1.96 × its uncertainty), or null without one. */
export function margin95(point: Pick<TrendPoint, "uncertainty" | "value">): number | null {
  return point.value !== null && point.uncertainty !== null && Number.isFinite(point.uncertainty)
    ? 1.96 * point.uncertainty
    : null;
}

/** Error bars of a series: ± the 95 % margin of each visit's value; undefined when no point has one. */
export function uncertaintyBars(points: readonly TrendPoint[]): (number | null)[] | undefined {
  const bars = points.map(margin95);
  return bars.some((b) => b !== null) ? bars : undefined;
}

/** True when the point's change from the previous visit reaches a published MCID. */
export function reachesMcid(point: Pick<TrendPoint, "mcid_level">): boolean {
  return point.mcid_level !== null;
}

export type TrendDirection = "up" | "down" | "stable" | "unknown";

/** The series a summary is about: the one with the most values (ties: the richest configuration, first). */
export function primarySeries(trend: MetricTrend | undefined): TrendSeries | undefined {
  if (!trend) return undefined;
  let best: TrendSeries | undefined;
  let bestCount = -1;
  for (const series of trend.series) {
    const count = series.points.filter((p) => p.value !== null).length;
    if (count > bestCount) {
      best = series;
      bestCount = count;
    }
  }
  return best;
}

/**
 * Direction of the latest change of a series: the last value against the one before it. A change smaller
 * than the threshold (the smallest MCID when there is one) is "stable"; fewer than two values: "unknown".
 */
export function trendDirection(values: (number | null)[], threshold = 0): TrendDirection {
  const finite = values.filter((v): v is number => v !== null && Number.isFinite(v));
  if (finite.length < 2) return "unknown";
  const last = finite[finite.length - 1] ?? 0;
  const previous = finite[finite.length - 2] ?? 0;
  const change = last - previous;
  if (Math.abs(change) < Math.max(threshold, 1e-9)) return "stable";
  return change > 0 ? "up" : "down";
}

export function smallestMcid(trend: MetricTrend | undefined): number | undefined {
  if (!trend || trend.mcid.length === 0) return undefined;
  return Math.min(...trend.mcid.map((m) => m.value));
}

export interface McidBand {
  /** The reference value the band is centred on (the series' first value: the baseline visit). */
  reference: number;
  lower: number;
  upper: number;
  mcid: number;
}

/**
 * The MCID band of a series: baseline ± the smallest published MCID. Points outside it differ from the
 * first visit by a clinically important amount. Undefined without a MCID or without any value.
 */
export function mcidBand(values: (number | null)[], mcid: number | undefined): McidBand | undefined {
  if (mcid === undefined || !(mcid > 0)) return undefined;
  const reference = values.find((v): v is number => v !== null && Number.isFinite(v));
  if (reference === undefined) return undefined;
  return { reference, lower: reference - mcid, upper: reference + mcid, mcid };
}

/**
 * The ± SD error bars of a series (one entry per point; null where a point has no SD), or undefined when
 * no point has one (metrics without an SD, such as gait speed and cadence, get no error bars).
 */
export function sdErrorBars(points: readonly TrendPoint[]): (number | null)[] | undefined {
  const sds = points.map((p) => (p.value !== null && p.sd !== null && Number.isFinite(p.sd) ? p.sd : null));
  return sds.some((sd) => sd !== null) ? sds : undefined;
}

/** Hover text of a point's spread: " ± 0.045 (n = 42)", or "" without an SD. */
export function sdLabel(point: TrendPoint): string {
  if (point.sd === null || !Number.isFinite(point.sd)) return "";
  return ` ± ${point.sd.toPrecision(2)}${point.n === null ? "" : ` (n = ${String(point.n)})`}`;
}
