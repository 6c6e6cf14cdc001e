interface ProgressBarProps {
  label: string;
  /** 0 … 1 */
  value: number;
  detail?: string;
}

/** A labelled progress bar whose text is announced politely to screen readers. */
export function ProgressBar({ label, value, detail }: ProgressBarProps) {
  const pct = Math.round(Math.min(1, Math.max(0, value)) * 100);
  return (
    <div className="progress">
      <div className="progress__label">
        <span>{label}</span>
        <span aria-live="polite">
          {pct}%{detail ? ` · ${detail}` : ""}
        </span>
      </div>
      <progress max={100} value={pct} aria-label={label}>
        {pct}%
      </progress>
    </div>
  );
}
