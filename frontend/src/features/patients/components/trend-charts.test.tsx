import { screen } from "@testing-library/react";
import { describe, expect, it, vi } from "vitest";
import type { MetricTrend, TrendPoint } from "@/lib/trends";
import { trendAnalysis, trendPoint as point } from "@/testing/trends";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { TrendChart, TrendCharts } from "./trend-charts";

vi.mock("@/components/charts/load-plotly", () => import("@/testing/plotly-mock"));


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
      series("medication OFF · straight walk", [point(2, 0.5), point(3, 0.674)]),
      series("treadmill · straight walk", [point(1, 0.61)]),
    ]);
    renderWithProviders(<TrendChart trend={t} visitAt={visits} analyses={new Map()} />);
    expect(
      screen.getByText(/^Shaded band: the first visit of medication OFF · straight walk \(Dec 1, 2026\), 0\.500 ± 0\.036 m/),
    ).toBeInTheDocument();
  });

  it("with one series, it is simply the first visit", () => {
    renderWithProviders(<TrendChart trend={trend([series("medication OFF · straight walk", [point(1, 0.61)])])} visitAt={visits} analyses={new Map()} />);
    expect(screen.getByText(/^Shaded band: first visit, 0\.610 ± 0\.036 m/)).toBeInTheDocument();
  });
});

describe("the trends' data-quality list", () => {
  it("names a visit without a common clock and what it has no values for", async () => {
    const patient = "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21";
    const body = {
      patient_id: patient,
      shown: { trend_sensors: null, trend_method: "best", min_steps_for_mean: 10, label: "the most sensors" },
      visits: [{ visit_id: "v1", visit_at: visits.get("v1"), condition: null, test: "straight_walk", test_label: "" }],
      analyses: [
        trendAnalysis(1, {
          config: { sensors: 2, thigh: null, method: "best" },
          config_label: "",
          n_steps_found: 228,
          n_steps_used: 226,
          share_used: 0.99,
          split_unknown: true,
        }),
      ],
      current_length_version: "gaitcore-0.3.2",
      visits_on_older_version: 0,
      metrics: [trend([series("straight walk", [point(1, 0.61)])])],
    };
    mockFetch((request) =>
      Promise.resolve(
        new URL(request.url).pathname === `/api/v1/patients/${patient}/trends`
          ? jsonResponse(body)
          : jsonResponse({ detail: "not found" }, 404),
      ),
    );
    renderWithProviders(<TrendCharts patientId={patient} />);
    expect(await screen.findByText(/1 without a common clock/)).toBeInTheDocument();
    expect(screen.getByTestId("trend-quality")).toHaveTextContent(
      "the leg sensors had no common clock: no left/right step length, asymmetry or double support",
    );
  });
});
