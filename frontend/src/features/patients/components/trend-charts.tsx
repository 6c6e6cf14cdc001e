import type { Layout, PlotData } from "plotly.js-dist-min";
import { useCallback, useMemo } from "react";
import { useNavigate } from "react-router";
import { ScatterChart, seriesColor, type ChartPoint } from "@/components/charts";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { useTrends, type MetricTrend, type TrendsOut } from "../api/patients";
import { visitDateAxis } from "../date-axis";
import { mcidBand, primarySeries, reachesMcid, sdErrorBars, sdLabel, smallestMcid, visitDates } from "../trends";

/** The longitudinal charts of the patient page, in this order. */
export const TREND_CHART_METRICS = [
  "step_length_m",
  "cadence_spm",
  "gait_speed_mps",
  "step_length_asymmetry_pct",
] as const;

function TrendChart({ trend, visitAt }: { trend: MetricTrend; visitAt: ReadonlyMap<string, string> }) {
  const navigate = useNavigate();
  const data = useMemo<PlotData[]>(
    () =>
      trend.series.map((series, i) => {
        const sds = sdErrorBars(series.points);
        return {
          mode: "lines+markers",
          name: series.key,
          x: series.points.map((p) => visitAt.get(p.visit_id) ?? null),
          y: series.points.map((p) => p.value),
          customdata: series.points.map((p) => p.analysis_id),
          text: series.points.map(sdLabel),
          line: { color: seriesColor(i) },
          marker: {
            color: seriesColor(i),
            size: series.points.map((p) => (reachesMcid(p) ? 13 : 8)),
            symbol: series.points.map((p) => (reachesMcid(p) ? "star" : "circle")),
          },
          ...(sds
            ? {
                error_y: {
                  type: "data" as const,
                  array: sds,
                  visible: true,
                  color: seriesColor(i),
                  thickness: 1.2,
                  width: 4,
                },
              }
            : {}),
          hovertemplate: `%{x|%Y-%m-%d}<br>${trend.label}: %{y:.3g}%{text} ${trend.unit}<extra>${series.key}</extra>`,
        };
      }),
    [trend, visitAt],
  );
  const withSd = data.some((trace) => trace.error_y !== undefined);
  const band = mcidBand(primarySeries(trend)?.points.map((p) => p.value) ?? [], smallestMcid(trend));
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
  const bars = withSd ? "Error bars: ± 1 SD over the steps of each visit. " : "";
  const description = band
    ? `Shaded band: first visit ${band.reference.toFixed(3)} ± ${String(band.mcid)} ${trend.unit} (minimal clinically important difference). ★ marks a change from the previous visit that reaches it. ${bars}Select a point to open that visit's session.`
    : `${bars}Select a point to open that visit's session.`;
  return (
    <ScatterChart
      name={`trend-${trend.metric}`}
      label={`${trend.label} per visit (${String(trend.series.length)} configuration${trend.series.length === 1 ? "" : "s"}, ${String(points)} points)`}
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
  return (
    <section className="card" aria-labelledby="trends-title">
      <h2 id="trends-title">Trends</h2>
      {trends.isPending && <Spinner label="Loading trends…" />}
      {trends.isError && <ErrorMessage error={trends.error} title="Could not load the trends" />}
      {trends.data && (
        <TrendChartsBody trends={trends.data} />
      )}
    </section>
  );
}

function TrendChartsBody({ trends }: { trends: TrendsOut }) {
  const { metrics } = trends;
  const visitAt = useMemo(() => visitDates(trends), [trends]);
  const shown = TREND_CHART_METRICS.map((name) => metrics.find((m) => m.metric === name)).filter(
    (m): m is MetricTrend => m !== undefined,
  );
  if (shown.every((m) => m.series.length === 0)) {
    return <p className="muted">No finished analyses yet: upload a recording of a visit to see trends.</p>;
  }
  return (
    <div className="chart-grid">
      {shown.map((trend) => (
        <TrendChart key={trend.metric} trend={trend} visitAt={visitAt} />
      ))}
    </div>
  );
}
