/** Plain explanations of the step quality flags (docs/metrics.md). Flagged steps are kept, never dropped. */
export const FLAG_EXPLANATIONS: Record<string, string> = {
  turning: "taken while turning",
  not_converged: "the angle estimate had not settled yet",
  clipped: "a sensor reached the end of its range (clipping)",
  implausible_length: "length outside 5–120 cm or far from the patient's other steps",
  irregular: "step time far from the others, or the same foot struck twice in a row",
  stumble: "a stumble was detected",
  bout_start: "first step of a walking bout (gait initiation)",
  weak_anchor: "2-sensor estimate without a standing start: the left/right split is less certain",
  backward: "a backward step",
};

/** Flags that do not keep a step out of the means (informational only). */
export const INFORMATIONAL_FLAGS = new Set(["backward", "weak_anchor"]);

export function explainFlag(flag: string): string {
  return FLAG_EXPLANATIONS[flag] ?? flag.replaceAll("_", " ");
}

/** True when the step's flags keep it out of the session means. */
export function isExcluded(flags: readonly string[]): boolean {
  return flags.some((f) => !INFORMATIONAL_FLAGS.has(f));
}

/** One sentence for a step's flags, e.g. "Excluded from the means: taken while turning." */
export function describeFlags(flags: readonly string[]): string {
  if (flags.length === 0) return "Included in the means.";
  const text = flags.map(explainFlag).join("; ");
  return isExcluded(flags) ? `Excluded from the means: ${text}.` : `Included in the means (note: ${text}).`;
}

/** Count of steps per flag, most frequent first. */
export function countFlags(steps: readonly { flags: readonly string[] }[]): [string, number][] {
  const counts = new Map<string, number>();
  for (const step of steps) for (const f of step.flags) counts.set(f, (counts.get(f) ?? 0) + 1);
  return [...counts].sort((a, b) => b[1] - a[1] || a[0].localeCompare(b[0]));
}
