import { render, screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { MetricsCards } from "./session-tables";

const summary = (mean: number) => ({ mean, sd: 0.05, cv_pct: 8, n: 60 });
const metrics = (swapped: boolean) => ({
  step_length_m: { both: summary(0.68), left: summary(0.68), right: summary(0.68) },
  step_length_asymmetry_pct: 0.1,
  step_length_symmetry_index_pct: 0.1,
  side_consistency: { swapped },
});

describe("MetricsCards", () => {
  it("says the sides swap instead of showing a symmetric-looking asymmetry", () => {
    render(<MetricsCards metrics={metrics(true)} />);
    expect(screen.getByText("left/right swap")).toBeInTheDocument();
    expect(screen.queryByText("0.1 %")).not.toBeInTheDocument();
    expect(screen.getByText(/no per-side values/)).toBeInTheDocument();
  });
  it("shows the asymmetry when the sides are consistent", () => {
    render(<MetricsCards metrics={metrics(false)} />);
    expect(screen.getByText("0.1 %")).toBeInTheDocument();
  });
});
