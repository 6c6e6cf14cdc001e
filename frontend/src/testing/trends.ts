import type { TrendAnalysis, TrendPoint } from "@/lib/trends";

/**
 * The trends endpoint's pieces for tests: a reliable 4-sensor point and analysis of visit `v<visit>` (analysis
 * `a<visit>`); `more` overrides any field.
 */
export function trendPoint(visit: number, value: number | null, more: Partial<TrendPoint> = {}): TrendPoint {
  return {
    visit_id: `v${String(visit)}`,
    analysis_id: `a${String(visit)}`,
    value,
    sd: 0.04,
    n: 40,
    uncertainty: 0.01,
    reliable: true,
    change: null,
    compared_with: null,
    change_margin: null,
    mcid_level: null,
    real_change: null,
    ...more,
  };
}

export function trendAnalysis(visit: number, more: Partial<TrendAnalysis> = {}): TrendAnalysis {
  return {
    analysis_id: `a${String(visit)}`,
    visit_id: `v${String(visit)}`,
    config: { sensors: 4, thigh: null, method: "best" },
    config_label: "4 sensors (shanks and thighs), default method",
    n_steps_found: 40,
    n_steps_used: 40,
    exclusions: [],
    warnings: [],
    sides_swapped: false,
    reliable: true,
    length_version: "gaitcore-0.3.2",
    older_version: false,
    partial: false,
    share_used: null,
    split_unknown: false,
    ...more,
  };
}
