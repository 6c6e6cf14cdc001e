import type { Schemas } from "@/api/client";

type MetricTrend = Schemas["MetricTrend"];

/** The series with the most values (the one the plain-language sentences talk about). */
function mainSeries(trend: MetricTrend) {
  return [...trend.series].sort(
    (a, b) => b.points.filter((p) => p.value !== null).length - a.points.filter((p) => p.value !== null).length,
  )[0];
}

const WORDS: Record<
  string,
  { name: string; verb: "was" | "were"; unit: (v: number) => string; more: string; less: string }
> = {
  step_length_m: {
    name: "Your steps",
    verb: "were",
    unit: (v) => `${(v * 100).toFixed(0)} cm long`,
    more: "longer",
    less: "shorter",
  },
  gait_speed_mps: {
    name: "Your walking speed",
    verb: "was",
    unit: (v) => `${v.toFixed(2)} metres per second`,
    more: "faster",
    less: "slower",
  },
  cadence_spm: {
    name: "Your step rate",
    verb: "was",
    unit: (v) => `${v.toFixed(0)} steps per minute`,
    more: "quicker",
    less: "slower",
  },
};

/** One plain sentence per metric for the patient, e.g. "Your steps were 58 cm long … 4 cm longer …". */
export function plainSentence(trend: MetricTrend): string | undefined {
  const words = WORDS[trend.metric];
  const series = mainSeries(trend);
  if (!words || !series) return undefined;
  const values = series.points.filter((p) => p.value !== null);
  const last = values[values.length - 1];
  if (last?.value == null) return undefined;
  const now = `${words.name} ${words.verb} on average ${words.unit(last.value)} at your latest visit`;
  const previous = values[values.length - 2];
  if (previous?.value == null || last.change === null) return `${now}.`;
  const change = last.change;
  const direction = change >= 0 ? words.more : words.less;
  const size =
    trend.metric === "step_length_m"
      ? `${Math.abs(change * 100).toFixed(1)} cm`
      : trend.metric === "gait_speed_mps"
        ? `${Math.abs(change).toFixed(2)} m/s`
        : `${Math.abs(change).toFixed(0)} steps per minute`;
  // a change that rounds to nothing is not "0 steps per minute slower"
  const same = /^0(\.0+)? /.test(size);
  const matters = trend.mcid.length === 0
    ? ""
    : last.mcid_level !== null
      ? " This change is large enough to matter in daily life."
      : " This change is small: within the normal variation from one visit to the next.";
  if (same) return `${now}, about the same as at the visit before.${matters}`;
  return `${now}, ${size} ${direction} than at the visit before.${matters}`;
}
