import { render, screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { TrendArrow } from "./trend-arrow";

describe("TrendArrow", () => {
  it("says the direction in words, not only with an arrow", () => {
    render(<TrendArrow direction="down" />);
    expect(screen.getByText("shorter")).toBeInTheDocument();
    expect(screen.getByText("↓")).toHaveAttribute("aria-hidden", "true");
  });
});
