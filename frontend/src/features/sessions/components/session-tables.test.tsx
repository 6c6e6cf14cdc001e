import { render, screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import type { Step } from "../api/sessions";
import { flagsOnEveryStep, StepsTable } from "./session-tables";

/** Steps of a 2-shank recording without a common clock (tripod-treadmill): every step is `unsynchronised`. */
function steps(): Step[] {
  const flags = [["bout_start", "unsynchronised"], ["unsynchronised"], ["unsynchronised"], ["unsynchronised", "freezing"]];
  return flags.map((f, i) => ({
    index: i,
    side: i % 2 === 0 ? "right" : "left",
    heel_strike_s: 6 + i * 0.6,
    length_m: 0.3 + i * 0.1,
    duration_s: i === 0 ? null : 0.5,
    flags: f,
  })) as unknown as Step[];
}

describe("StepsTable", () => {
  it("says a flag every step carries once, above the table, not in each row", () => {
    render(<StepsTable steps={steps()} excludedFlags={new Set(["bout_start", "implausible_length"])} />);
    expect(
      screen.getByText(
        "Every step: the shank sensors do not share a clock: the foot's strides hold, the left/right step split is not known.",
      ),
    ).toBeInTheDocument();
    const rows = within(screen.getByRole("table")).getAllByRole("row").slice(1);
    expect(rows.map((r) => r.lastElementChild?.textContent)).toEqual([
      "first step of a walking bout (gait initiation)",
      "–",
      "–",
      "inside a freezing-of-gait episode: trembling or shuffling in place, not a step of walking",
    ]);
  });

  it("'Flagged steps only' shows the steps with a flag of their own", async () => {
    render(<StepsTable steps={steps()} excludedFlags={new Set(["bout_start"])} />);
    await userEvent.click(screen.getByLabelText("Flagged steps only"));
    const rows = within(screen.getByRole("table")).getAllByRole("row").slice(1);
    expect(rows.map((r) => r.firstElementChild?.textContent)).toEqual(["1", "4"]);
  });

  it("keeps every flag in the rows when no flag is on all steps (and for a single step)", () => {
    expect(flagsOnEveryStep([{ flags: ["turning"] }])).toEqual([]);
    expect(flagsOnEveryStep([{ flags: ["turning", "weak_anchor"] }, { flags: ["weak_anchor"] }])).toEqual(["weak_anchor"]);
    expect(flagsOnEveryStep([{ flags: ["turning"] }, { flags: [] }])).toEqual([]);
  });
});
