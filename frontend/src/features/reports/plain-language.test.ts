import { describe, expect, it } from "vitest";
import type { Schemas } from "@/api/client";
import { trendAnalysis, trendPoint } from "@/testing/trends";
import { PATIENT_REASONS, plainFreezing, plainSentence, plainSteps, type PlainContext } from "./plain-language";

type TrendPoint = Schemas["TrendPoint"];
type TrendAnalysis = Schemas["TrendAnalysis"];

function point(value: number, change: number | null, visit: number, more: Partial<TrendPoint> = {}): TrendPoint {
  const compared_with = change === null ? null : `v${String(visit - 1)}`;
  return trendPoint(visit, value, { change, compared_with, uncertainty: null, n: 10, sd: null, ...more });
}

function trend(metric: string, points: TrendPoint[], mcid = false): Schemas["MetricTrend"] {
  return {
    label: metric,
    metric,
    unit: "",
    mcid: mcid ? [{ label: "meaningful", value: 0.036, source: "PD" }] : [],
    series: [
      {
        key: "4 sensors · best · medication ON · straight_walk",
        label: "medication ON · straight walk",
        condition: "medication ON",
        test: "straight_walk",
        config: { sensors: 4, thigh: null, method: "best" },
        points,
      },
    ],
  };
}

function analysis(id: string, used: number, found: number): TrendAnalysis {
  const exclusions = [{ flag: "turning", label: "turning", count: found - used }];
  return trendAnalysis(1, { analysis_id: id, visit_id: "v", config_label: "", n_steps_found: found, n_steps_used: used, exclusions });
}

const context: PlainContext = {
  visitAt: new Map([
    ["v1", "2026-01-05T10:00:00Z"],
    ["v2", "2026-02-05T10:00:00Z"],
  ]),
  analyses: new Map(),
};

describe("plainSentence", () => {
  it("agrees the verb with the subject and names the condition compared", () => {
    expect(plainSentence(trend("step_length_m", [point(0.6, null, 1), point(0.64, 0.04, 2)]), context)).toBe(
      "Your steps were on average 64 cm long at your latest visit (medication ON), 4.0 cm longer than at your last visit in the same condition.",
    );
    expect(plainSentence(trend("gait_speed_mps", [point(1.3, null, 1), point(1.2, -0.1, 2)]), context)).toBe(
      "Your walking speed was on average 1.20 metres per second at your latest visit (medication ON), 0.10 m/s slower than at your last visit in the same condition.",
    );
  });

  it("calls a change that rounds to nothing 'about the same'", () => {
    expect(plainSentence(trend("cadence_spm", [point(110.35, null, 1), point(110.1, -0.25, 2)]), context)).toMatch(
      /110 steps per minute .*, about the same as at your last visit in the same condition\.$/,
    );
  });

  it("calls a change real only when the analysis says it exceeds the MCID and the uncertainty", () => {
    const real = point(0.7, 0.1, 2, { mcid_level: "meaningful", real_change: true, uncertainty: 0.01 });
    const noisy = point(0.7, 0.1, 2, { mcid_level: "meaningful", real_change: false, uncertainty: 0.08 });
    expect(plainSentence(trend("step_length_m", [point(0.6, null, 1), real], true), context)).toBe(
      "Your steps were on average 70 cm long (give or take 2 cm) at your latest visit (medication ON), 10.0 cm longer than at your last visit in the same condition. This is a real change, large enough to matter in daily life.",
    );
    const sentence = plainSentence(trend("step_length_m", [point(0.6, null, 1), noisy], true), context);
    expect(sentence).toContain("give or take 16 cm");
    expect(sentence).toContain("The measurement is not precise enough to be sure this is a real change.");
    expect(sentence).not.toContain("matter in daily life");
  });

  it("says why a real change can be smaller than the give or take of the value", () => {
    // ± 1.96 × 0.05 m = 9.8 cm on the value (its real-walking error), the change 5 cm judged real on its own margin
    const real = point(0.65, 0.05, 2, { mcid_level: "meaningful", real_change: true, uncertainty: 0.05, change_margin: 0.02 });
    const sentence = plainSentence(trend("step_length_m", [point(0.6, null, 1), real], true), context);
    expect(sentence).toContain("give or take 10 cm");
    expect(sentence).toContain("This is a real change, large enough to matter in daily life. It is smaller than the give or take");
  });

  it("says an unreliable average is not compared, and on how many steps a value rests", () => {
    const weak = point(0.4, null, 2, { reliable: false });
    const withSteps = { ...context, analyses: new Map([["a2", analysis("a2", 6, 90)]]) };
    expect(plainSentence(trend("step_length_m", [point(0.6, null, 1), weak], true), withSteps)).toBe(
      "Your steps were on average 40 cm long at your latest visit (medication ON). Too few steps could be measured at that visit for a dependable average, so it is not compared with earlier visits. This is based on 6 of your 90 steps; the others were left out: steps taken while turning.",
    );
    expect(plainSteps(analysis("a", 40, 40))).toBe("This is based on 40 of your 40 steps.");
    // the patient version never shows the clinician's technical label
    const settling = { ...analysis("b", 253, 260), exclusions: [{ flag: "not_converged", label: "angle estimate not settled", count: 5 }] };
    expect(plainSteps(settling)).toBe(
      "This is based on 253 of your 260 steps; the others were left out, mostly the first steps, while the sensors settled.",
    );
    const unknown = { ...analysis("c", 9, 10), exclusions: [{ flag: "new_flag", label: "new flag", count: 1 }] };
    expect(plainSteps(unknown)).toBe("This is based on 9 of your 10 steps; the others were left out: steps that could not be measured reliably.");
  });
});

describe("the patient version's precision and shares (newuser2 item 23)", () => {
  it("gives the margin with the value's precision and unit words", () => {
    const noisy = point(0.61, null, 1, { uncertainty: 0.0714 });
    const sentence = plainSentence(trend("step_length_m", [noisy], true), context);
    expect(sentence).toContain("61 cm long (give or take 14 cm)");
    const speed = plainSentence(trend("gait_speed_mps", [point(0.94, null, 1, { uncertainty: 0.107 })], true), context);
    expect(speed).toContain("0.94 metres per second (give or take 0.21 metres per second)");
  });
  it("says 'mostly' only when the main reason is most of the steps left out", () => {
    const two = (count: number) => ({
      ...analysis("d", 20, 22),
      exclusions: [
        { flag: "bout_start", label: "first step of a walk", count },
        { flag: "turning", label: "turning", count: 1 },
      ],
    });
    expect(plainSteps(two(1))).toBe("This is based on 20 of your 22 steps; the others were left out, among them the first step of each walk.");
    expect(plainSteps(two(2))).toBe("This is based on 20 of your 22 steps; the others were left out: the first step of each walk.");
    const most = { ...analysis("e", 10, 13), exclusions: [{ flag: "bout_start", label: "", count: 2 }] };
    expect(plainSteps(most)).toContain("left out, mostly the first step of each walk");
  });
});

describe("plainFreezing", () => {
  const visitAt = new Map([
    ["v1", "2026-11-03T10:00:00+00:00"],
    ["v2", "2026-12-01T10:00:00+00:00"],
  ]);
  function withFreezing(visit: string, freezing: NonNullable<TrendAnalysis["freezing"]> | null): TrendAnalysis {
    return { ...analysis(`a-${visit}`, 10, 12), visit_id: visit, freezing };
  }
  const frozen = {
    percent_time_frozen: 50.7,
    n_episodes: 4,
    total_duration_s: 61,
    analysed_duration_s: 120.3,
    model_version: "fog-hgb2-083cdc75",
  };

  it("gives the latest visit's time frozen, what it is a share of, and the detector's limits", () => {
    const none = { ...frozen, percent_time_frozen: 0, n_episodes: 0, total_duration_s: 0 };
    const text = plainFreezing([withFreezing("v2", frozen), withFreezing("v1", none)], visitAt) ?? "";
    expect(text).toContain("4 moments when your feet seemed stuck to the floor (freezing): 51 % of the time");
    expect(text).toContain("of the 2 minutes measured");
    expect(text).toContain("misses some freezing");
  });

  it("says so when nothing was detected, and nothing without the detector", () => {
    const none = { ...frozen, percent_time_frozen: 0, n_episodes: 0, total_duration_s: 0, analysed_duration_s: 45 };
    expect(plainFreezing([withFreezing("v1", none)], visitAt)).toContain("no moment");
    expect(plainFreezing([withFreezing("v1", none)], visitAt)).toContain("in the 45 seconds measured");
    expect(plainFreezing([withFreezing("v1", null)], visitAt)).toBeUndefined();
  });
});

describe("PATIENT_REASONS", () => {
  // The flags that can keep a step out of the means: gaitcore.steplength.STEP_FLAGS without its
  // INFORMATIONAL_FLAGS (backward, weak_anchor, freezing) — gaitcore.metrics.DEFAULT_EXCLUDED_FLAGS, also the
  // step flags of features/sessions/flags.ts without its INFORMATIONAL_FLAGS (written out here: a feature
  // does not import another's files).
  const EXCLUDING = [
    "turning",
    "not_converged",
    "implausible_length",
    "clipped",
    "gyro_clipped",
    "irregular",
    "stumble",
    "bout_start",
    "unsynchronised",
  ];

  it("has a patient reason for every flag that can keep a step out of the means", () => {
    for (const flag of EXCLUDING) expect(PATIENT_REASONS[flag], flag).toMatch(/\w/);
  });

  it("tells a patient why steps without a common clock were left out", () => {
    const a = {
      ...analysis("a1", 10, 116),
      exclusions: [{ flag: "unsynchronised", label: "no common clock", count: 106 }],
    };
    const text = plainSteps(a);
    expect(text).toContain("left out: steps whose left/right split is not known");
    expect(text).toContain("the two leg sensors were not started together");
    expect(text).not.toContain("could not tell apart");
  });
});
