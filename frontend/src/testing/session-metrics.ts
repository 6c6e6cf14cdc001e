import type { SessionMetrics, SidedSummary, Summary } from "@/features/sessions/api/sessions";

/** One quantity's summary over 60 steps (SD 0.05). */
export function summary(mean: number | null, more: Partial<Summary> = {}): Summary {
  return { mean, sd: mean === null ? null : 0.05, cv_pct: mean === null ? null : 8, n: mean === null ? 0 : 60, ...more };
}

/** The same summary overall and per side. */
export function sided(mean: number | null): SidedSummary {
  return { both: summary(mean), left: summary(mean), right: summary(mean) };
}

/**
 * A result's `metrics` for tests (the API's SessionMetricsOut): a steady 4-sensor walk of 64 steps, all in the
 * means, shared clock, no swap; `more` overrides any field. The later parts (`side_consistency`, `clocks`,
 * `pelvis_rotation`, `freezing`) are left out, as in an analysis stored before them, unless given.
 */
export function sessionMetrics(more: Partial<SessionMetrics> = {}): SessionMetrics {
  return {
    n_steps: 64,
    n_steps_left: 32,
    n_steps_right: 32,
    n_steps_included: 64,
    n_steps_by_flag: {},
    excluded_flags: ["turning"],
    step_length_m: sided(0.62),
    stride_length_m: sided(1.24),
    step_time_s: sided(0.55),
    stride_time_s: sided(1.1),
    stance_pct: sided(61),
    swing_pct: sided(39),
    double_support_pct: sided(22),
    cadence_spm: 109,
    gait_speed_mps: 1.13,
    walking_time_s: 35.2,
    distance_m: 39.7,
    step_length_symmetry_index_pct: 1.5,
    step_length_asymmetry_pct: 1.5,
    step_time_symmetry_index_pct: -0.8,
    step_time_asymmetry_pct: 0.8,
    swing_time_symmetry_index_pct: 1.2,
    swing_time_asymmetry_pct: 1.2,
    gait_asymmetry_pct: 1.9,
    definitions: "docs/metrics.md",
    ...more,
  };
}
