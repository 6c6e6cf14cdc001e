import type { SessionMetrics } from "./api/sessions";

/** Plain explanations of the step quality flags (docs/metrics.md). Flagged steps are kept, never dropped. */
export const FLAG_EXPLANATIONS: Record<string, string> = {
  turning: "taken while turning",
  not_converged: "the angle estimate had not settled yet",
  clipped: "a sensor reached the end of its range (clipping)",
  gyro_clipped: "the gyroscope reached the end of its range: the angle is unreliable until the next stance",
  implausible_length: "length outside 5–120 cm or far from the patient's other steps",
  irregular: "step time far from the others, or the same foot struck twice in a row",
  stumble: "a stumble was detected",
  bout_start: "first step of a walking bout (gait initiation)",
  weak_anchor: "2-sensor estimate without a standing start: the left/right split is less certain",
  backward: "a backward step",
  unsynchronised:
    "the shank sensors do not share a clock: the foot's strides hold, the left/right step split is not known",
  freezing: "inside a freezing-of-gait episode: trembling or shuffling in place, not a step of walking",
};

/**
 * Flags that describe the whole recording, not one step: every step carries them, so they are said once for
 * the session and neither repeated on each row nor counted by the "flagged steps" filter.
 */
export const SESSION_FLAGS = new Set(["unsynchronised"]);

/**
 * The session-wide flags of these steps: the SESSION_FLAGS they carry, and any informational flag every one of
 * several steps carries (e.g. `weak_anchor` on a whole 2-sensor walk without a standing start). A flag that keeps
 * steps out of the means stays on each row even when every step has it (a walk that is all turning says why on
 * every row and in the "flagged steps" filter).
 */
export function sessionFlags(steps: readonly { flags: readonly string[] }[]): string[] {
  const named = [...SESSION_FLAGS].filter((f) => steps.some((s) => s.flags.includes(f)));
  const [first, ...rest] = steps;
  const everyStep =
    rest.length > 0 ? (first?.flags ?? []).filter((f) => INFORMATIONAL_FLAGS.has(f) && rest.every((s) => s.flags.includes(f))) : [];
  return [...new Set([...named, ...everyStep])];
}

/** A step's own flags: without the session-wide ones (`session`: from sessionFlags). */
export function ownFlags(flags: readonly string[], session: readonly string[] = [...SESSION_FLAGS]): string[] {
  return flags.filter((f) => !session.includes(f));
}

/** True when the steps' left/right split is not known (no common clock): each foot's strides are. */
export function splitUnknown(steps: readonly { flags: readonly string[] }[]): boolean {
  return steps.some(stepSplitUnknown);
}

/** True when this step's share of its foot's stride is not known (no common clock): it has no length, no step time. */
export function stepSplitUnknown(step: { flags: readonly string[] }): boolean {
  return step.flags.includes("unsynchronised");
}

const known = (v: number | null | undefined): boolean => v !== null && v !== undefined;

/**
 * True for an analysis without a common clock stored before the step table kept each foot's stride (`stride_m`,
 * migration 2026_12_24_1230): its split-unknown steps still carry per-step lengths or times that span the two
 * clocks (analyses since store none for them, with any number of sensors), and its mean step time is theirs, not
 * half of each stride. Told from the steps themselves: the algorithm version did not change with it. Analysed
 * again, a 2-sensor one has the strides (`stridesMeasured`).
 */
export function storedWithoutStrides(
  steps: readonly {
    flags: readonly string[];
    length_m?: number | null;
    duration_s?: number | null;
    stride_m?: number | null;
  }[],
): boolean {
  return (
    steps.some((s) => stepSplitUnknown(s) && (known(s.length_m) || known(s.duration_s))) &&
    !steps.some((s) => known(s.stride_m))
  );
}

/**
 * True when this configuration measures each foot's stride without a common clock: only the 2-sensor
 * integration does (the 3- and 4-sensor geometry gives step lengths, which need the left/right split).
 */
export function stridesMeasured(sensors: number): boolean {
  return sensors === 2;
}

/** What a session-wide flag means for the step table and chart, said once. */
export const SESSION_FLAG_NOTES: Record<string, string> = {
  unsynchronised:
    "The two shank sensors were recorded without a common clock. Each foot's strides are known and shown; how a stride divides into a left and a right step, and each step's time, are not (– in the table).",
};

/**
 * The note for a session-wide flag with this many sensors: without a common clock only the 2-sensor
 * configuration measures each foot's strides; the 3- and 4-sensor geometry needs one clock for every step.
 */
export function sessionFlagNote(flag: string, sensors: number): string | undefined {
  if (flag === "unsynchronised" && sensors > 2) {
    return "The shank sensors were recorded without a common clock, which the 3- and 4-sensor geometry needs: each step's length and time are not known (– in the table). A 2-sensor analysis of this recording gives each foot's strides.";
  }
  return SESSION_FLAG_NOTES[flag];
}

/** Flags that do not keep a step out of the means when the analysis does not say (older results). */
export const INFORMATIONAL_FLAGS = new Set(["backward", "weak_anchor", "freezing"]);

/**
 * The flags that kept steps out of this analysis's means, as the analysis reports them
 * (`metrics.excluded_flags`: with 3 or 4 sensors a clipped accelerometer is informational, with 2 it is not);
 * `undefined` for results that do not carry the list.
 */
export function excludedFlagsOf(metrics: Pick<SessionMetrics, "excluded_flags"> | undefined): ReadonlySet<string> | undefined {
  return metrics ? new Set(metrics.excluded_flags) : undefined;
}

export function explainFlag(flag: string): string {
  return FLAG_EXPLANATIONS[flag] ?? flag.replaceAll("_", " ");
}

/**
 * A flag's explanation on a step whose left/right split is unknown (no common clock): `implausible_length`
 * is judged on the step's own length — its share of the stride, which is not shown — not on the stride, so the
 * row says so rather than "length outside 5–120 cm" next to a length of "–".
 */
export function explainStepFlag(flag: string, splitUnknown: boolean): string {
  if (splitUnknown && flag === "implausible_length") {
    return "the step's own length (its share of the stride, not shown without a common clock) was outside 5–120 cm or far from the other steps: the strides it is part of are left out of the means";
  }
  return explainFlag(flag);
}

/** True when the flag keeps a step out of the means (`excluded`: the analysis's own list, when known). */
export function flagExcludes(flag: string, excluded?: ReadonlySet<string>): boolean {
  return excluded ? excluded.has(flag) : !INFORMATIONAL_FLAGS.has(flag);
}

/** True when the step's flags keep it out of the session means. */
export function isExcluded(flags: readonly string[], excluded?: ReadonlySet<string>): boolean {
  return flags.some((f) => flagExcludes(f, excluded));
}

/** One sentence for a step's flags, e.g. "Excluded from the means: taken while turning." */
export function describeFlags(flags: readonly string[], excluded?: ReadonlySet<string>): string {
  if (flags.length === 0) return "Included in the means.";
  const text = flags.map(explainFlag).join("; ");
  return isExcluded(flags, excluded) ? `Excluded from the means: ${text}.` : `Included in the means (note: ${text}).`;
}

/** Count of steps per flag, most frequent first. */
export function countFlags(steps: readonly { flags: readonly string[] }[]): [string, number][] {
  const counts = new Map<string, number>();
  for (const step of steps) for (const f of step.flags) counts.set(f, (counts.get(f) ?? 0) + 1);
  return [...counts].sort((a, b) => b[1] - a[1] || a[0].localeCompare(b[0]));
}
