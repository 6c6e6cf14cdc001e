import type { PlotData } from "plotly.js-dist-min";
import { isRealChange, margin95, stepsUsedLabel, type MetricTrend, type TrendAnalysis, type TrendPoint } from "@/lib/trends";
import { seriesColor } from "./colors";

/** Colour of unreliable visits (too few steps): grey, hollow, off the line. */
export const UNRELIABLE_COLOR = "#6b6b6b";

/**
 * Hover text of a point: " ± 0.016 · 35 of 116 steps used (…)"; an unreliable mean, a swap, a split not known
 * (no common clock), a real change named.
 */
export function pointText(point: TrendPoint, analysis: TrendAnalysis | undefined): string {
  const m = margin95(point);
  const parts = [m === null ? "" : ` ± ${m.toPrecision(2)}`];
  const used = stepsUsedLabel(analysis);
  if (used) parts.push(used);
  if (!point.reliable) parts.push("unreliable: too few steps in the means");
  if (analysis?.partial === true) parts.push("partial: the means rest on fewer than half of the steps");
  if (analysis?.sides_swapped === true) parts.push("left and right swap inside this recording");
  if (analysis?.split_unknown === true) parts.push("no common clock between the leg sensors: left/right split not known");
  if (isRealChange(point)) parts.push("a real change from the previous visit of this condition");
  return parts.join(" · ");
}

/**
 * The Plotly traces of a metric's trend, used by the patient page and the report alike: per series (one
 * configuration, condition and test) its reliable visits on a line with ± their 95 % margin and a star for
 * a real change, and its unreliable visits (fewer steps than the clinic's minimum) apart, hollow and grey.
 * Names and texts carry user text (the condition): the Chart escapes them; the hover template shows them
 * through `%{fullData.name}` / `%{text}`, never spliced into its markup.
 */
export function trendTraces(
  trend: MetricTrend,
  visitAt: ReadonlyMap<string, string>,
  analyses: ReadonlyMap<string, TrendAnalysis>,
): PlotData[] {
  return trend.series.flatMap((series, i) => {
    const parts = [
      { points: series.points.filter((p) => p.reliable), reliable: true },
      { points: series.points.filter((p) => !p.reliable && p.value !== null), reliable: false },
    ].filter((part) => part.points.length > 0);
    return parts.map(({ points, reliable }) => {
      const bars = reliable ? points.map(margin95) : [];
      const withBars = bars.some((b) => b !== null);
      const trace: Partial<PlotData> = {
        type: "scatter",
        mode: reliable ? "lines+markers" : "markers",
        name: reliable ? series.label : `${series.label} — unreliable (too few steps)`,
        x: points.map((p) => visitAt.get(p.visit_id) ?? null),
        y: points.map((p) => p.value),
        customdata: points.map((p) => p.analysis_id),
        text: points.map((p) => pointText(p, analyses.get(p.analysis_id))),
        line: { color: seriesColor(i) },
        marker: {
          color: reliable ? seriesColor(i) : UNRELIABLE_COLOR,
          size: points.map((p) => (isRealChange(p) ? 13 : 8)),
          symbol: points.map((p) => (isRealChange(p) ? "star" : reliable ? "circle" : "circle-open")),
        },
        ...(withBars ? { error_y: { type: "data" as const, array: bars, visible: true } } : {}),
        hovertemplate: `%{x|%Y-%m-%d}<br>${trend.label}: %{y:.3g}%{text} ${trend.unit}<extra>%{fullData.name}</extra>`,
      };
      return trace as PlotData;
    });
  });
}
