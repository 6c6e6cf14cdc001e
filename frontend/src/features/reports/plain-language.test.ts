import { describe, expect, it } from "vitest";
import type { Schemas } from "@/api/client";
import { plainSentence } from "./plain-language";

type TrendPoint = Schemas["TrendPoint"];

function point(value: number, change: number | null, visit: number): TrendPoint {
  return {
    analysis_id: `a${String(visit)}`,
    change,
    mcid_level: null,
    n: 10,
    sd: null,
    value,
    visit_id: `v${String(visit)}`,
  };
}

function trend(metric: string, values: [number, number]): Schemas["MetricTrend"] {
  const [first, last] = values;
  return {
    label: metric,
    metric,
    unit: "",
    mcid: [],
    series: [
      {
        key: "4 sensors · best",
        config: { sensors: 4, thigh: null, method: "best" },
        points: [point(first, null, 1), point(last, last - first, 2)],
      },
    ],
  };
}

describe("plainSentence", () => {
  it("agrees the verb with the subject", () => {
    expect(plainSentence(trend("step_length_m", [0.6, 0.64]))).toBe(
      "Your steps were on average 64 cm long at your latest visit, 4.0 cm longer than at the visit before.",
    );
    expect(plainSentence(trend("gait_speed_mps", [1.3, 1.2]))).toBe(
      "Your walking speed was on average 1.20 metres per second at your latest visit, 0.10 m/s slower than at the visit before.",
    );
  });

  it("calls a change that rounds to nothing 'about the same'", () => {
    expect(plainSentence(trend("cadence_spm", [110.35, 110.1]))).toBe(
      "Your step rate was on average 110 steps per minute at your latest visit, about the same as at the visit before.",
    );
  });
});
