import type { Schemas } from "@/api/client";
import { margin95 } from "@/lib/trends";

type MetricTrend = Schemas["MetricTrend"];
type TrendPoint = Schemas["TrendPoint"];
type TrendSeries = Schemas["TrendSeries"];
type TrendAnalysis = Schemas["TrendAnalysis"];

/** What a sentence needs besides the metric: when each visit took place, what each value rests on. */
export interface PlainContext {
  visitAt: ReadonlyMap<string, string>;
  analyses: ReadonlyMap<string, TrendAnalysis>;
}

const WORDS: Record<
  string,
  {
    name: string;
    verb: "was" | "were";
    unit: (v: number) => string;
    size: (v: number) => string;
    /** The "give or take" of a value, in the value's own unit and precision. */
    margin: (v: number) => string;
    more: string;
    less: string;
  }
> = {
  step_length_m: {
    name: "Your steps",
    verb: "were",
    unit: (v) => `${(v * 100).toFixed(0)} cm long`,
    size: (v) => `${Math.abs(v * 100).toFixed(1)} cm`,
    margin: (v) => `${Math.abs(v * 100).toFixed(0)} cm`,
    more: "longer",
    less: "shorter",
  },
  gait_speed_mps: {
    name: "Your walking speed",
    verb: "was",
    unit: (v) => `${v.toFixed(2)} metres per second`,
    size: (v) => `${Math.abs(v).toFixed(2)} m/s`,
    margin: (v) => `${Math.abs(v).toFixed(2)} metres per second`,
    more: "faster",
    less: "slower",
  },
  cadence_spm: {
    name: "Your step rate",
    verb: "was",
    unit: (v) => `${v.toFixed(0)} steps per minute`,
    size: (v) => `${Math.abs(v).toFixed(0)} steps per minute`,
    margin: (v) => `${Math.abs(v).toFixed(0)} steps per minute`,
    more: "quicker",
    less: "slower",
  },
};

/** The newest point with a value over every series (the patient's latest visit), and its series. */
function latest(trend: MetricTrend, visitAt: ReadonlyMap<string, string>): [TrendSeries, TrendPoint] | undefined {
  let found: [TrendSeries, TrendPoint] | undefined;
  for (const series of trend.series) {
    for (const p of series.points) {
      if (p.value === null) continue;
      const at = visitAt.get(p.visit_id) ?? "";
      if (!found || at >= (visitAt.get(found[1].visit_id) ?? "")) found = [series, p];
    }
  }
  return found;
}

/**
 * Why steps were left out of the means, in the patient's words (the clinician's labels are technical: "angle
 * estimate not settled"): one for every flag that can keep a step out.
 */
export const PATIENT_REASONS: Record<string, string> = {
  turning: "steps taken while turning",
  not_converged: "the first steps, while the sensors settled",
  clipped: "fast movements beyond what the sensors measure",
  gyro_clipped: "fast movements beyond what the sensors measure",
  implausible_length: "steps too short or too long to be measured reliably",
  irregular: "steps with an unusual rhythm",
  stumble: "a stumble",
  bout_start: "the first step of each walk",
  backward: "backward steps",
  unsynchronised: "steps whose left/right split is not known, as the two leg sensors were not started together",
};

/** "35 of your 116 steps; the others were left out, mostly steps taken while turning." */
export function plainSteps(a: TrendAnalysis | undefined): string {
  if (a?.n_steps_used == null || a.n_steps_found === null) return "";
  const main = a.exclusions[0];
  const reason = main ? (PATIENT_REASONS[main.flag] ?? "steps that could not be measured reliably") : "";
  // a flag counts steps, and a step may carry several: "mostly" only when the main reason is most of them
  const leftOut = a.n_steps_found - a.n_steps_used;
  const share = main === undefined ? "" : main.count >= leftOut ? ": " : 2 * main.count > leftOut ? ", mostly " : ", among them ";
  const why = main && leftOut > 0 ? `; the others were left out${share}${reason}` : "";
  const part = a.partial ? " That is fewer than half of them, so it may not describe your whole walk." : "";
  return `This is based on ${String(a.n_steps_used)} of your ${String(a.n_steps_found)} steps${why}.${part}`;
}

/**
 * One plain sentence per metric for the patient, e.g. "Your steps were on average 64 cm long (give or take
 * 2 cm) at your latest visit (medication ON), 4.0 cm longer than at your last visit in the same condition."
 * A change is only judged between visits of the same condition; it is called real only when the analysis
 * says it exceeds both the clinically important difference and the change's margin. That margin leaves out
 * the method's systematic error on real walking (assumed to be the same at every visit analysed alike), which
 * the "give or take" of a value includes — so a real change smaller than the give or take says why.
 */
export function plainSentence(trend: MetricTrend, context: PlainContext): string | undefined {
  const words = WORDS[trend.metric];
  const found = latest(trend, context.visitAt);
  if (!words || !found) return undefined;
  const [series, last] = found;
  const value = last.value ?? 0;
  const m95 = margin95(last);
  const margin = m95 === null ? "" : ` (give or take ${words.margin(m95)})`;
  const condition = series.condition ? ` (${series.condition})` : "";
  const now = `${words.name} ${words.verb} on average ${words.unit(value)}${margin} at your latest visit${condition}`;
  const steps = plainSteps(context.analyses.get(last.analysis_id));
  const tail = steps ? ` ${steps}` : "";
  if (!last.reliable) {
    return `${now}. Too few steps could be measured at that visit for a dependable average, so it is not compared with earlier visits.${tail}`;
  }
  if (last.change === null) return `${now}.${tail}`;
  const size = words.size(last.change);
  const direction = last.change >= 0 ? words.more : words.less;
  // a change that rounds to nothing is not "0 steps per minute slower"
  const same = /^0(\.0+)? /.test(size);
  const against = "your last visit in the same condition";
  const matters =
    trend.mcid.length === 0
      ? ""
      : last.real_change === true
        ? m95 !== null && Math.abs(last.change) < m95
          ? " This is a real change, large enough to matter in daily life. It is smaller than the give or take because most of that is an error of the measurement expected to be the same at every visit."
          : " This is a real change, large enough to matter in daily life."
        : last.mcid_level !== null
          ? " The measurement is not precise enough to be sure this is a real change."
          : " This change is small: within the normal variation from one visit to the next.";
  if (same) return `${now}, about the same as at ${against}.${matters}${tail}`;
  return `${now}, ${size} ${direction} than at ${against}.${matters}${tail}`;
}

/** A duration in the patient's words: "45 seconds", "3 minutes". */
function plainDuration(seconds: number): string {
  if (seconds < 90) {
    const s = Math.round(seconds);
    return `${String(s)} second${s === 1 ? "" : "s"}`;
  }
  const m = Math.round(seconds / 60);
  return `${String(m)} minute${m === 1 ? "" : "s"}`;
}

/**
 * Freezing of gait at the patient's latest visit analysed with the detector, in plain words, e.g. "At your latest
 * visit the sensors noticed 2 moments when your feet seemed stuck to the floor (freezing), 12 % of the 3 minutes
 * measured." — with the detector's limits; undefined when no visit ran the detector.
 */
export function plainFreezing(analyses: readonly TrendAnalysis[], visitAt: ReadonlyMap<string, string>): string | undefined {
  let last: TrendAnalysis | undefined;
  for (const a of analyses) {
    if (!a.freezing) continue;
    if (!last || (visitAt.get(a.visit_id) ?? "") >= (visitAt.get(last.visit_id) ?? "")) last = a;
  }
  const f = last?.freezing;
  if (!f) return undefined;
  const measured = f.analysed_duration_s == null ? "" : ` of the ${plainDuration(f.analysed_duration_s)} measured`;
  const caveat =
    " This detection is new: it misses some freezing and sometimes sees freezing that was not there, so your care team checks it against what they saw.";
  if (f.n_episodes === 0) {
    const within = f.analysed_duration_s == null ? "" : ` in the ${plainDuration(f.analysed_duration_s)} measured`;
    return `At your latest visit the sensors noticed no moment when your feet seemed stuck to the floor (freezing)${within}.${caveat}`;
  }
  const times = f.n_episodes === 1 ? "1 moment" : `${String(f.n_episodes)} moments`;
  return `At your latest visit the sensors noticed ${times} when your feet seemed stuck to the floor (freezing): ${f.percent_time_frozen.toFixed(0)} % of the time${measured}.${caveat}`;
}

/** How many visits the patient version sums up: only those with a result (a visit whose recording could not be
 * analysed has nothing to sum up), and how many more have none yet. */
export function visitsSummed(report: { visits: readonly unknown[]; trends: { analyses: readonly Pick<TrendAnalysis, "visit_id">[] } }): string {
  const analysed = new Set(report.trends.analyses.map((a) => a.visit_id)).size;
  const without = Math.max(report.visits.length - analysed, 0);
  const visits = (n: number) => `${String(n)} visit${n === 1 ? "" : "s"}`;
  const found = analysed === 0 ? "No visit has a result yet." : `This page sums up what they found at ${visits(analysed)}.`;
  if (analysed === 0 || without === 0) return found;
  return `${found} ${without === 1 ? "1 more visit has" : `${String(without)} more visits have`} no result yet.`;
}
