import type { TrendDirection } from "@/lib/trends";

const TEXT: Record<TrendDirection, { arrow: string; label: string }> = {
  up: { arrow: "↑", label: "longer" },
  down: { arrow: "↓", label: "shorter" },
  stable: { arrow: "→", label: "stable" },
  unknown: { arrow: "–", label: "not enough visits" },
};

/** Direction of the step-length trend, as an arrow with a text label (never colour alone). */
export function TrendArrow({ direction }: { direction: TrendDirection }) {
  const { arrow, label } = TEXT[direction];
  return (
    <span className={`trend-arrow trend-arrow--${direction}`}>
      <span aria-hidden="true">{arrow}</span> {label}
    </span>
  );
}
