import type { Layout, PlotData } from "plotly.js-dist-min";
import { useCallback, useMemo, useState } from "react";
import { useNavigate } from "react-router";
import { ScatterChart, trendTraces, type ChartPoint } from "@/components/charts";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDate } from "@/lib/format";
import { analysisIndex, mcidBand, primarySeries, smallestMcid, stepsUsedLabel, visitDates } from "@/lib/trends";
import { useTrends, type MetricTrend, type TrendAnalysis, type TrendsOut } from "../api/patients";
import { visitDateAxis } from "../date-axis";
import { OlderVersionNotice } from "./reanalyse-notice";

/** The longitudinal charts of the patient page, in this order. */
export const TREND_CHART_METRICS = [
  "step_length_m",
  "cadence_spm",
  "gait_speed_mps",
  "step_length_asymmetry_pct",
  "percent_time_frozen",
] as const;

export function TrendChart({
  trend,
  visitAt,
  analyses,
}: {
  trend: MetricTrend;
  visitAt: ReadonlyMap<string, string>;
  analyses: ReadonlyMap<string, TrendAnalysis>;
}) {
  const navigate = useNavigate();
  const data = useMemo<PlotData[]>(() => trendTraces(trend, visitAt, analyses), [trend, visitAt, analyses]);
  const withSd = data.some((trace) => trace.error_y !== undefined);
  const primary = primarySeries(trend);
  const band = mcidBand(primary?.points.map((p) => p.value) ?? [], smallestMcid(trend));
  // with several series the band is one series' first visit: name it and its date
  const baseline = primary?.points.find((p) => p.value !== null && Number.isFinite(p.value));
  const baselineAt = baseline ? visitAt.get(baseline.visit_id) : undefined;
  const bandOf =
    trend.series.length > 1 && primary
      ? `the first visit of ${primary.label}${baselineAt ? ` (${formatDate(baselineAt)})` : ""}`
      : "first visit";
  const xaxis = useMemo(() => visitDateAxis(data.flatMap((trace) => trace.x as (string | null)[])), [data]);
  const layout = useMemo<Partial<Layout>>(
    () => ({
      xaxis,
      shapes: band
        ? [
            {
              type: "rect",
              xref: "paper",
              yref: "y",
              x0: 0,
              x1: 1,
              y0: band.lower,
              y1: band.upper,
              fillcolor: "#1b7f4b",
              opacity: 0.12,
              layer: "below",
              line: { width: 0 },
            },
          ]
        : [],
    }),
    [band?.lower, band?.upper, xaxis], // eslint-disable-line react-hooks/exhaustive-deps
  );
  const open = useCallback(
    (point: ChartPoint) => {
      if (typeof point.customdata === "string") void navigate(`/analyses/${point.customdata}`);
    },
    [navigate],
  );
  const points = trend.series.reduce((n, s) => n + s.points.length, 0);
  const bars = withSd
    ? "Error bars: ± the 95 % margin of each visit's value (its steps' standard error and the configuration's error on real walking). "
    : "";
  const apart = "One line per condition and test; hollow grey markers: unreliable visits (too few steps), not compared. ";
  const description = band
    ? `Shaded band: ${bandOf}, ${band.reference.toFixed(3)} ± ${String(band.mcid)} ${trend.unit} (minimal clinically important difference). ★ marks a real change from the previous visit of the same condition: it reaches the MCID and exceeds the margin of the change (the visits' standard errors and the simulator error; the real-walking error is assumed to repeat between visits and cancel, not verified — it is included when the two visits were analysed with another version of the step-length estimation or another body size). ${apart}${bars}Select a point to open that visit's session.`
    : `${apart}${bars}Select a point to open that visit's session.`;
  return (
    <ScatterChart
      name={`trend-${trend.metric}`}
      label={`${trend.label} per visit (${String(trend.series.length)} series, ${String(points)} points)`}
      description={description}
      data={data}
      xTitle="visit date (date)"
      yTitle={`${trend.label.toLowerCase()} (${trend.unit})`}
      xType="date"
      layout={layout}
      height={300}
      onPointClick={open}
    />
  );
}

export function TrendCharts({ patientId }: { patientId: string }) {
  const trends = useTrends(patientId);
  const [dismissed, setDismissed] = useState(false);
  const older = trends.data?.visits_on_older_version ?? 0;
  return (
    <section className="card" aria-labelledby="trends-title">
      <h2 id="trends-title">Trends</h2>
      {trends.isPending && <Spinner label="Loading trends…" />}
      {trends.isError && <ErrorMessage error={trends.error} title="Could not load the trends" />}
      {trends.data && older > 0 && !dismissed && (
        <OlderVersionNotice
          patientId={patientId}
          count={older}
          currentVersion={trends.data.current_length_version}
          onDone={() => setDismissed(true)}
        />
      )}
      {trends.data && <TrendChartsBody trends={trends.data} />}
    </section>
  );
}

/**
 * Visits whose values need a caveat: too few steps, a left/right swap, no common clock (no left/right split:
 * the trends give no per-side step length, asymmetry or double support), data-quality warnings.
 */
function DataQuality({ trends, visitAt }: { trends: TrendsOut; visitAt: ReadonlyMap<string, string> }) {
  const flagged = trends.analyses.filter(
    (a) => !a.reliable || a.partial || a.sides_swapped === true || a.split_unknown || a.warnings.length > 0,
  );
  const unreliable = trends.analyses.filter((a) => !a.reliable).length;
  const partial = trends.analyses.filter((a) => a.partial).length;
  const swapped = trends.analyses.filter((a) => a.sides_swapped === true).length;
  const noClock = trends.analyses.filter((a) => a.split_unknown).length;
  return (
    <div className="trend-quality">
      <p className="muted" data-testid="trends-shown">
        Showing {trends.shown.label}; other analyses of a recording are on its session&apos;s comparison panel.
      </p>
      {flagged.length > 0 && (
        <details open={flagged.some((a) => !a.reliable || a.partial || a.sides_swapped === true)}>
          <summary>
            Data quality: notes on {flagged.length} visit{flagged.length === 1 ? "" : "s"}
            {unreliable > 0 && ` · ${String(unreliable)} unreliable`}
            {partial > 0 && ` · ${String(partial)} partial`}
            {swapped > 0 && ` · ${String(swapped)} left/right swap${swapped === 1 ? "" : "s"}`}
            {noClock > 0 && ` · ${String(noClock)} without a common clock`}
          </summary>
          <ul className="plain-list" data-testid="trend-quality">
            {flagged.map((a) => (
              <li key={a.analysis_id}>
                <strong>{formatDate(visitAt.get(a.visit_id) ?? "")}</strong>: {stepsUsedLabel(a)}
                {!a.reliable &&
                  ` — unreliable: fewer than ${String(trends.shown.min_steps_for_mean)} steps, not compared`}
                {a.partial &&
                  ` — partial: the means rest on ${a.share_used === null || a.share_used === undefined ? "fewer than half" : `${String(Math.round(100 * a.share_used))} %`} of the steps, not the whole walk`}
                {a.sides_swapped && " — left and right swap inside the recording: no asymmetry"}
                {a.split_unknown &&
                  " — the leg sensors had no common clock: no left/right step length, asymmetry or double support"}
                {a.warnings.length > 0 && (
                  <details>
                    <summary>
                      {a.warnings.length} data-quality note{a.warnings.length === 1 ? "" : "s"}
                    </summary>
                    <ul>
                      {a.warnings.map((w) => (
                        <li key={w}>{w}</li>
                      ))}
                    </ul>
                  </details>
                )}
              </li>
            ))}
          </ul>
        </details>
      )}
    </div>
  );
}

function TrendChartsBody({ trends }: { trends: TrendsOut }) {
  const { metrics } = trends;
  const visitAt = useMemo(() => visitDates(trends), [trends]);
  const analyses = useMemo(() => analysisIndex(trends), [trends]);
  const shown = TREND_CHART_METRICS.map((name) => metrics.find((m) => m.metric === name)).filter(
    (m): m is MetricTrend => m !== undefined,
  );
  if (shown.every((m) => m.series.length === 0)) {
    return <p className="muted">No finished analyses yet: upload a recording of a visit to see trends.</p>;
  }
  return (
    <>
      <DataQuality trends={trends} visitAt={visitAt} />
      <div className="chart-grid">
        {shown.map((trend) => (
          <TrendChart key={trend.metric} trend={trend} visitAt={visitAt} analyses={analyses} />
        ))}
      </div>
    </>
  );
}
