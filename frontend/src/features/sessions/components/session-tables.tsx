import { useId, useMemo, useState } from "react";
import { fmt } from "@/lib/format";
import type { AnalysisResult, SessionMetrics, SidedSummary, Step, Summary } from "../api/sessions";
import {
  countFlags,
  describeFlags,
  explainFlag,
  explainStepFlag,
  flagExcludes,
  isExcluded,
  ownFlags,
  sessionFlagNote,
  sessionFlags,
  stepSplitUnknown,
  storedWithoutStrides,
  stridesMeasured,
} from "../flags";

type Coverage = AnalysisResult["coverage"];

/** The session-wide conditions of the step table (SESSION_FLAGS), each said once. */
export function SessionFlagNotes({ steps, sensors }: { steps: readonly Step[]; sensors: number }) {
  const flags = sessionFlags(steps);
  if (flags.length === 0) return null;
  return (
    <div className="notice" role="note">
      {flags.map((f) => (
        <p key={f}>{sessionFlagNote(f, sensors) ?? `Every step: ${explainFlag(f)}.`}</p>
      ))}
    </div>
  );
}

export function FlagLegend({ steps, excludedFlags }: { steps: readonly Step[]; excludedFlags?: ReadonlySet<string> | undefined }) {
  // the session-wide flags are said once above the chart, not listed as a flag of every step
  const session = sessionFlags(steps);
  const counts = countFlags(steps.map((s) => ({ flags: ownFlags(s.flags, session) })));
  const excluded = steps.filter((s) => isExcluded(s.flags, excludedFlags)).length;
  const splitUnknown = steps.some(stepSplitUnknown);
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
                <code>{flag}</code> ({n}): {explainStepFlag(flag, splitUnknown)}
                {flagExcludes(flag, excludedFlags) ? "" : " — for information, still included"}
              </li>
            ))}
          </ul>
        </>
      )}
    </section>
  );
}

export function StepsTable({ steps, excludedFlags }: { steps: readonly Step[]; excludedFlags?: ReadonlySet<string> | undefined }) {
  const id = useId();
  const [flaggedOnly, setFlaggedOnly] = useState(false);
  // "flagged" is a step's own flags: a flag every step carries (SESSION_FLAGS) would make the filter show all
  const session = useMemo(() => sessionFlags(steps), [steps]);
  const own = (s: Step) => ownFlags(s.flags, session);
  const shown = flaggedOnly ? steps.filter((s) => own(s).length > 0) : steps;
  const strides = steps.some((s) => s.stride_m !== null && s.stride_m !== undefined);
  return (
    <section aria-labelledby={`${id}-title`}>
      <div className="toolbar">
        <h3 id={`${id}-title`}>Steps</h3>
        <label className="choice">
          <input type="checkbox" checked={flaggedOnly} onChange={(e) => setFlaggedOnly(e.target.checked)} />
          Flagged steps only
        </label>
      </div>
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
              {strides && <th scope="col">Stride (m)</th>}
              <th scope="col">Flags</th>
            </tr>
          </thead>
          <tbody>
            {shown.map((s) => (
              <tr key={s.index} className={isExcluded(s.flags, excludedFlags) ? "row--flagged" : undefined}>
                <td>{s.index + 1}</td>
                <td>{s.side}</td>
                <td>{fmt(s.heel_strike_s, 2)}</td>
                {/* without a common clock a step has no length and no time (an older analysis still stored them) */}
                <td>{fmt(stepSplitUnknown(s) ? null : s.length_m, 3)}</td>
                <td>{fmt(stepSplitUnknown(s) ? null : s.duration_s, 3)}</td>
                {strides && <td>{fmt(s.stride_m, 3)}</td>}
                <td title={describeFlags(s.flags, excludedFlags)}>
                  {own(s).length === 0 ? "–" : own(s).map((f) => explainStepFlag(f, stepSplitUnknown(s))).join("; ")}
                </td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </section>
  );
}

function meanSd(s: Summary, digits: number, unit: string): string {
  if (s.mean === null) return "–";
  return `${fmt(s.mean, digits)} ± ${fmt(s.sd, digits)} ${unit}`;
}

/**
 * True when the analysis found the left and right step lengths exchanging their values inside the recording
 * (`side_consistency` is absent in an analysis stored before the check: not swapped).
 */
export function sidesSwapped(metrics: Pick<SessionMetrics, "side_consistency">): boolean {
  return metrics.side_consistency?.swapped === true;
}

/** True when the analysis was told the shank sensors have no common clock (no left/right split). */
export function clocksSeparate(metrics: Pick<SessionMetrics, "clocks">): boolean {
  return metrics.clocks?.verdict === "separate";
}

function pct(share: number | null | undefined): string {
  return share === null || share === undefined ? "–" : `${String(Math.round(100 * share))} %`;
}

/** Why the steps left out of the means were left out, most frequent first: "58 taken while turning, …". */
function exclusionReasons(metrics: Pick<SessionMetrics, "n_steps_by_flag" | "excluded_flags">, top = 3): string {
  const excluded = metrics.excluded_flags;
  return Object.entries(metrics.n_steps_by_flag)
    .filter(([f, n]) => excluded.includes(f) && n > 0)
    .sort((a, b) => b[1] - a[1] || a[0].localeCompare(b[0]))
    .slice(0, top)
    .map(([f, n]) => `${String(n)} ${explainFlag(f)}`)
    .join(", ");
}

/**
 * A visible warning when the means rest on fewer than half of the session's steps (`coverage.partial`) or on
 * fewer than the clinic's minimum (`coverage.few`): docs/metrics.md, "What a mean rests on".
 */
export function CoverageNotice({ metrics, coverage }: { metrics: SessionMetrics; coverage: Coverage }) {
  if (!coverage.partial && !coverage.few) return null;
  const reasons = exclusionReasons(metrics);
  return (
    <div className="notice" role="note" aria-label="What the means rest on">
      <p>
        <strong>
          These means rest on {coverage.n_included} of the {coverage.n_steps} steps ({pct(coverage.share)}).
        </strong>{" "}
        {coverage.partial &&
          `Fewer than half of the session's steps: they describe the steps left in, not the whole walk${reasons ? ` (left out: ${reasons})` : ""}. `}
        {coverage.few &&
          `Fewer than the clinic's minimum of ${String(coverage.min_steps)} steps: not reliable, and not used as a baseline in the trends.`}
      </p>
    </div>
  );
}

export function MetricsCards({
  metrics,
  coverage,
  steps,
  sensors,
}: {
  metrics: SessionMetrics;
  coverage?: Coverage | undefined;
  /** the analysis's steps: they tell an analysis stored before each foot's strides were kept */
  steps: readonly Step[];
  /** the analysis's configuration: only 2 sensors measure each foot's stride without a common clock */
  sensors: number;
}) {
  const step = metrics.step_length_m;
  const swapped = sidesSwapped(metrics);
  const separate = clocksSeparate(metrics);
  // stored before each foot's strides were kept: its mean step time spans the two clocks (not half of each stride)
  const oldTime = separate && storedWithoutStrides(steps);
  const time = metrics.step_time_s;
  // no common clock and no stride per foot (3 or 4 sensors): no step time at all
  const noTime = separate && !oldTime && time.both.mean === null;
  const noSplit = "no common clock: the left/right split is not known";
  // what each mean rests on: its own n of the session's steps, flagged when the means are partial
  const warned = coverage !== undefined && (coverage.partial || coverage.few) ? " — see the warning" : "";
  const of = (n: number | null | undefined) =>
    coverage && n !== null && n !== undefined
      ? `from ${String(n)} of ${String(coverage.n_steps)} steps${warned}`
      : undefined;
  // The asymmetries compare the side means: the step length asymmetry rests on each side's included steps, the
  // Plotnik gait asymmetry on the swing times of the regular gait cycles. The analysis gives them no margin.
  const sideN = (s: SidedSummary) => s.left.n + s.right.n;
  const bySide = (s: SidedSummary) => `left ${String(s.left.n)} · right ${String(s.right.n)}`;
  const swing = metrics.swing_pct;
  const asymmetryBasis = coverage
    ? `from ${String(sideN(step))} of ${String(coverage.n_steps)} steps (${bySide(step)})${warned}`
    : undefined;
  const plotnikBasis =
    coverage && sideN(swing) > 0
      ? `from the swing times of ${String(sideN(swing))} gait cycles (${bySide(swing)}) of ${String(coverage.n_steps)} steps${warned}`
      : undefined;
  const cards: { label: string; value: string; detail?: string; basis?: string | undefined }[] = [
    {
      label: "Step length",
      value: meanSd(step.both, 3, "m"),
      detail: swapped
        ? "left and right swap inside the recording: no per-side values"
        : separate
          ? `half of each foot's stride; ${noSplit}`
          : `left ${meanSd(step.left, 3, "m")} · right ${meanSd(step.right, 3, "m")}`,
      basis: of(step.both.n),
    },
    {
      label: "Gait speed",
      value: `${fmt(metrics.gait_speed_mps, 2)} m/s`,
      basis: of(coverage?.n_included),
    },
    {
      label: "Cadence",
      value: `${fmt(metrics.cadence_spm, 1)} steps/min`,
      basis: of(coverage?.n_included),
    },
    {
      label: "Step time",
      value: oldTime || noTime ? "not known" : meanSd(time.both, 3, "s"),
      detail:
        oldTime && stridesMeasured(sensors)
          ? `${noSplit}; analysed before the step time was taken from each foot's strides: analyse again`
          : oldTime || noTime
            ? noSplit
            : separate
              ? `half of each foot's stride time; ${noSplit}`
              : `left ${meanSd(time.left, 3, "s")} · right ${meanSd(time.right, 3, "s")}`,
      basis: oldTime || noTime ? undefined : of(time.both.n),
    },
    {
      label: "Stride length",
      value: meanSd(metrics.stride_length_m.both, 3, "m"),
      basis: of(metrics.stride_length_m.both.n),
    },
    {
      label: "Double support",
      value: separate ? "not known" : meanSd(metrics.double_support_pct.both, 1, "%"),
      ...(separate ? { detail: "needs both feet's events on one clock" } : {}),
      basis: separate ? undefined : of(metrics.double_support_pct.both.n),
    },
    {
      label: "Step length asymmetry",
      // A swap averages into a symmetric-looking number: say so instead of showing it.
      value: swapped ? "left/right swap" : separate ? "not known" : `${fmt(metrics.step_length_asymmetry_pct, 1)} %`,
      detail: swapped
        ? "the sides exchange their step lengths inside the recording (see the findings below)"
        : separate
          ? noSplit
          : `symmetry index ${fmt(metrics.step_length_symmetry_index_pct, 1)} % (> 0: left longer)`,
      basis: swapped || separate || metrics.step_length_asymmetry_pct === null ? undefined : asymmetryBasis,
    },
    {
      label: "Gait asymmetry (Plotnik)",
      value: `${fmt(metrics.gait_asymmetry_pct, 1)} %`,
      basis: metrics.gait_asymmetry_pct === null ? undefined : plotnikBasis,
    },
    {
      label: "Steps",
      value: `${String(metrics.n_steps)} (${String(metrics.n_steps_included)} in the means)`,
      detail: `left ${String(metrics.n_steps_left)} · right ${String(metrics.n_steps_right)}${coverage ? ` · the means rest on ${pct(coverage.share)} of the steps` : ""}`,
    },
    {
      label: "Walking",
      value: `${fmt(metrics.distance_m, 1)} m in ${fmt(metrics.walking_time_s, 1)} s`,
      basis: of(coverage?.n_included),
    },
  ];
  const warn = coverage !== undefined && (coverage.partial || coverage.few);
  return (
    <ul className="metric-cards" aria-label="Session metrics">
      {cards.map((c) => (
        <li key={c.label} className={warn && c.basis ? "metric-card metric-card--partial" : "metric-card"}>
          <span className="metric-card__label">{c.label}</span>
          <span className="metric-card__value">{c.value}</span>
          {c.detail && <span className="metric-card__detail">{c.detail}</span>}
          {c.basis && <span className="metric-card__detail metric-card__basis">{c.basis}</span>}
        </li>
      ))}
    </ul>
  );
}
