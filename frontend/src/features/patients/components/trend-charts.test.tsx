import { screen } from "@testing-library/react";
import { describe, expect, it, vi } from "vitest";
import type { MetricTrend, TrendPoint } from "@/lib/trends";
import { renderWithProviders } from "@/testing/test-utils";
import { TrendChart } from "./trend-charts";

vi.mock("@/components/charts/load-plotly", () => ({
  loadPlotly: () =>
    Promise.resolve({ react: () => Promise.resolve({ on: () => undefined }), purge: () => undefined }),
}));

const point = (visit: string, value: number): TrendPoint => ({
  visit_id: visit,
  analysis_id: `a-${visit}`,
  value,
  sd: 0.04,
  n: 40,
  uncertainty: 0.01,
  reliable: true,
  change: null,
  compared_with: null,
  change_margin: null,
  mcid_level: null,
  real_change: null,
});

const series = (label: string, points: TrendPoint[]) => ({
  key: label,
  label,
  condition: label,
  test: "straight_walk",
  config: { sensors: 4, thigh: null, method: "best" },
  points,
});

const trend = (s: ReturnType<typeof series>[]): MetricTrend =>
  ({ metric: "step_length_m", label: "Step length", unit: "m", mcid: [{ level: "meaningful", value: 0.036 }], series: s }) as unknown as MetricTrend;

const visits = new Map([
  ["v1", "2026-11-03T10:15:00+00:00"],
  ["v2", "2026-12-01T09:00:00+00:00"],
  ["v3", "2026-12-20T09:00:00+00:00"],
]);

describe("TrendChart's MCID band", () => {
  it("with several series, names the series and the date the band is centred on", () => {
    const t = trend([
      series("medication OFF · straight walk", [point("v2", 0.5), point("v3", 0.674)]),
      series("treadmill · straight walk", [point("v1", 0.61)]),
    ]);
    renderWithProviders(<TrendChart trend={t} visitAt={visits} analyses={new Map()} />);
    expect(
      screen.getByText(/^Shaded band: the first visit of medication OFF · straight walk \(Dec 1, 2026\), 0\.500 ± 0\.036 m/),
    ).toBeInTheDocument();
  });

  it("with one series, it is simply the first visit", () => {
    renderWithProviders(<TrendChart trend={trend([series("medication OFF · straight walk", [point("v1", 0.61)])])} visitAt={visits} analyses={new Map()} />);
    expect(screen.getByText(/^Shaded band: first visit, 0\.610 ± 0\.036 m/)).toBeInTheDocument();
  });
});
