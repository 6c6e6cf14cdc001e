import { useId, useMemo, useState } from "react";
import { fmt } from "@/lib/format";
import type { Step } from "../api/sessions";
import { countFlags, describeFlags, explainFlag, flagExcludes, isExcluded } from "../flags";

export function FlagLegend({ steps, excludedFlags }: { steps: readonly Step[]; excludedFlags?: ReadonlySet<string> | undefined }) {
  const counts = countFlags(steps);
  const excluded = steps.filter((s) => isExcluded(s.flags, excludedFlags)).length;
  return (
    <section aria-labelledby="flags-title" className="flag-legend">
      <h3 id="flags-title">Flagged steps</h3>
      {counts.length === 0 ? (
        <p>No step is flagged: every step enters the means.</p>
      ) : (
        <>
          <p>
            <span className="flag-mark" aria-hidden="true">
              ✕
            </span>{" "}
            {excluded} of {steps.length} steps are kept out of the means. Steps are flagged, never deleted:
          </p>
          <ul>
            {counts.map(([flag, n]) => (
              <li key={flag}>
                <code>{flag}</code> ({n}): {explainFlag(flag)}
                {flagExcludes(flag, excludedFlags) ? "" : " — for information, still included"}
              </li>
            ))}
          </ul>
        </>
      )}
    </section>
  );
}

/** The flags that every one of several steps carries (one step alone: none). */
export function flagsOnEveryStep(steps: readonly { flags: readonly string[] }[]): string[] {
  if (steps.length < 2) return [];
  const [first, ...rest] = steps;
  return (first?.flags ?? []).filter((f) => rest.every((s) => s.flags.includes(f)));
}

export function StepsTable({ steps, excludedFlags }: { steps: readonly Step[]; excludedFlags?: ReadonlySet<string> | undefined }) {
  const id = useId();
  const [flaggedOnly, setFlaggedOnly] = useState(false);
  // A flag on every step (unsynchronised clocks, a 2-sensor estimate without a standing start) is said once
  // above the table: repeated in each row it hid the flags that differ, and "flagged only" showed every step.
  const everyStep = useMemo(() => flagsOnEveryStep(steps), [steps]);
  const own = (s: Step) => s.flags.filter((f) => !everyStep.includes(f));
  const shown = flaggedOnly ? steps.filter((s) => own(s).length > 0) : steps;
  return (
    <section aria-labelledby={`${id}-title`}>
      <div className="toolbar">
        <h3 id={`${id}-title`}>Steps</h3>
        <label className="choice">
          <input type="checkbox" checked={flaggedOnly} onChange={(e) => setFlaggedOnly(e.target.checked)} />
          Flagged steps only
        </label>
      </div>
      {everyStep.length > 0 && (
        <p className="muted">
          Every step: {everyStep.map(explainFlag).join("; ")}
          {everyStep.some((f) => flagExcludes(f, excludedFlags)) ? " (kept out of the means)" : ""}.
        </p>
      )}
      <div className="table-wrap table-wrap--tall">
        <table className="table table--compact">
          <caption className="visually-hidden">Step table: {shown.length} steps</caption>
          <thead>
            <tr>
              <th scope="col">#</th>
              <th scope="col">Side</th>
              <th scope="col">Heel strike (s)</th>
              <th scope="col">Length (m)</th>
              <th scope="col">Step time (s)</th>
              <th scope="col">Flags</th>
            </tr>
          </thead>
          <tbody>
            {shown.map((s) => (
              <tr key={s.index} className={isExcluded(s.flags, excludedFlags) ? "row--flagged" : undefined}>
                <td>{s.index + 1}</td>
                <td>{s.side}</td>
                <td>{fmt(s.heel_strike_s, 2)}</td>
                <td>{fmt(s.length_m, 3)}</td>
                <td>{fmt(s.duration_s, 3)}</td>
                <td title={describeFlags(s.flags, excludedFlags)}>
                  {own(s).length === 0 ? "–" : own(s).map(explainFlag).join("; ")}
                </td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </section>
  );
}

interface SummaryValue {
  mean?: number | null;
  sd?: number | null;
  n?: number | null;
}

type Sided = Partial<Record<"both" | "left" | "right", SummaryValue>>;

function sided(metrics: Record<string, unknown>, key: string): Sided {
  const v = metrics[key];
  return typeof v === "object" && v !== null ? v : {};
}

function scalar(metrics: Record<string, unknown>, key: string): number | null {
  const v = metrics[key];
  return typeof v === "number" ? v : null;
}

function meanSd(s: SummaryValue | undefined, digits: number, unit: string): string {
  if (s?.mean === null || s?.mean === undefined) return "–";
  return `${fmt(s.mean, digits)} ± ${fmt(s.sd, digits)} ${unit}`;
}

/** True when the analysis found the left and right step lengths exchanging their values inside the recording. */
export function sidesSwapped(metrics: Record<string, unknown>): boolean {
  const check = metrics["side_consistency"];
  return typeof check === "object" && check !== null && (check as Record<string, unknown>)["swapped"] === true;
}

export function MetricsCards({ metrics }: { metrics: Record<string, unknown> }) {
  const step = sided(metrics, "step_length_m");
  const swapped = sidesSwapped(metrics);
  const cards: { label: string; value: string; detail?: string }[] = [
    {
      label: "Step length",
      value: meanSd(step.both, 3, "m"),
      detail: swapped
        ? "left and right swap inside the recording: no per-side values"
        : `left ${meanSd(step.left, 3, "m")} · right ${meanSd(step.right, 3, "m")}`,
    },
    { label: "Gait speed", value: `${fmt(scalar(metrics, "gait_speed_mps"), 2)} m/s` },
    { label: "Cadence", value: `${fmt(scalar(metrics, "cadence_spm"), 1)} steps/min` },
    { label: "Step time", value: meanSd(sided(metrics, "step_time_s").both, 3, "s") },
    { label: "Stride length", value: meanSd(sided(metrics, "stride_length_m").both, 3, "m") },
    { label: "Double support", value: meanSd(sided(metrics, "double_support_pct").both, 1, "%") },
    {
      label: "Step length asymmetry",
      // A swap averages into a symmetric-looking number: say so instead of showing it.
      value: swapped ? "left/right swap" : `${fmt(scalar(metrics, "step_length_asymmetry_pct"), 1)} %`,
      detail: swapped
        ? "the sides exchange their step lengths inside the recording (see the findings below)"
        : `symmetry index ${fmt(scalar(metrics, "step_length_symmetry_index_pct"), 1)} % (> 0: left longer)`,
    },
    { label: "Gait asymmetry (Plotnik)", value: `${fmt(scalar(metrics, "gait_asymmetry_pct"), 1)} %` },
    {
      label: "Steps",
      value: `${String(scalar(metrics, "n_steps") ?? "–")} (${String(scalar(metrics, "n_steps_included") ?? "–")} included)`,
      detail: `left ${String(scalar(metrics, "n_steps_left") ?? "–")} · right ${String(scalar(metrics, "n_steps_right") ?? "–")}`,
    },
    {
      label: "Walking",
      value: `${fmt(scalar(metrics, "distance_m"), 1)} m in ${fmt(scalar(metrics, "walking_time_s"), 1)} s`,
    },
  ];
  return (
    <ul className="metric-cards" aria-label="Session metrics">
      {cards.map((c) => (
        <li key={c.label} className="metric-card">
          <span className="metric-card__label">{c.label}</span>
          <span className="metric-card__value">{c.value}</span>
          {c.detail && <span className="metric-card__detail">{c.detail}</span>}
        </li>
      ))}
    </ul>
  );
}
