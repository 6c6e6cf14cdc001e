import { fireEvent, render, screen, within } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import type { Step } from "../api/sessions";
import { FlagLegend, SessionFlagNotes, StepsTable } from "./session-tables";

const u = "unsynchronised";
const steps: Step[] = [
  { index: 0, side: "right", heel_strike_s: 1, length_m: null, duration_s: null, stride_m: 0.41, flags: [u, "bout_start"] },
  { index: 1, side: "left", heel_strike_s: 1.3, length_m: null, duration_s: null, stride_m: 1.21, flags: [u] },
  { index: 2, side: "right", heel_strike_s: 2.2, length_m: null, duration_s: null, stride_m: 1.25, flags: [u] },
  { index: 3, side: "left", heel_strike_s: 2.5, length_m: null, duration_s: null, stride_m: 1.2, flags: [u, "turning"] },
];

describe("a session-wide flag (no common clock)", () => {
  it("says an implausible length on a no-clock row is about the step's hidden share, not the stride (item 18)", () => {
    const odd: Step[] = [
      ...steps.slice(0, 3),
      { index: 3, side: "left", heel_strike_s: 2.5, length_m: null, duration_s: null, stride_m: 0.29, flags: [u, "implausible_length"] },
    ];
    render(<StepsTable steps={odd} />);
    const row = within(screen.getByRole("table")).getByText("0.290").closest("tr");
    expect(row).toHaveTextContent("the step's own length (its share of the stride, not shown without a common clock)");
    expect(row).not.toHaveTextContent("length outside 5–120 cm");
  });
  it("is said once, not on every row, and the flagged-only filter keeps the steps' own flags", () => {
    render(
      <>
        <SessionFlagNotes steps={steps} sensors={2} />
        <FlagLegend steps={steps} />
        <StepsTable steps={steps} />
      </>,
    );
    expect(screen.getAllByText(/without a common clock/)).toHaveLength(1);
    expect(screen.queryByText(/do not share a clock/)).not.toBeInTheDocument();
    const table = screen.getByRole("table");
    expect(within(table).getAllByRole("row")).toHaveLength(1 + 4);
    expect(within(table).getByRole("columnheader", { name: "Stride (m)" })).toBeInTheDocument();
    expect(within(table).getByText("1.210")).toBeInTheDocument();
    fireEvent.click(screen.getByRole("checkbox", { name: "Flagged steps only" }));
    const rows = within(table).getAllByRole("row").slice(1);
    expect(rows.map((r) => within(r).getAllByRole("cell")[0]?.textContent)).toEqual(["1", "4"]);
  });
  it("an analysis stored before the strides were kept shows no per-step length or time either", () => {
    // migration 2026_12_24_1230: such steps kept a length and a time that span the two clocks, and no stride
    const old = steps.map((s, i) => ({ ...s, length_m: 0.3 + i / 100, duration_s: 0.5 + i / 100, stride_m: null }));
    render(<StepsTable steps={old} />);
    const table = screen.getByRole("table");
    expect(within(table).queryByRole("columnheader", { name: "Stride (m)" })).not.toBeInTheDocument();
    const rows = within(table).getAllByRole("row").slice(1);
    // length and step time: "–" as for a new analysis, never the stored numbers
    expect(rows.map((r) => [3, 4].map((k) => within(r).getAllByRole("cell")[k]?.textContent))).toEqual(Array(4).fill(["–", "–"]));
    expect(within(table).queryByText("0.300")).not.toBeInTheDocument();
    expect(within(table).queryByText("0.500")).not.toBeInTheDocument();
  });
  it("a recording with one clock shows each step's length and time, and has no session note", () => {
    const synced = steps.map((s, i) => ({ ...s, flags: [], length_m: 0.3 + i / 100, duration_s: 0.5 + i / 100 }));
    render(<StepsTable steps={synced} />);
    expect(screen.getByText("0.300")).toBeInTheDocument();
    expect(screen.getByText("0.530")).toBeInTheDocument();

    const { container } = render(<SessionFlagNotes steps={steps.map((s) => ({ ...s, flags: [] }))} sensors={2} />);
    expect(container).toBeEmptyDOMElement();
  });
  it("with 3 or 4 sensors says that no step is known, not that each foot's strides are", () => {
    for (const sensors of [3, 4]) {
      const { unmount } = render(<SessionFlagNotes steps={steps} sensors={sensors} />);
      const note = screen.getByRole("note");
      expect(note).toHaveTextContent("which the 3- and 4-sensor geometry needs");
      expect(note).not.toHaveTextContent("strides are known");
      unmount();
    }
    render(<SessionFlagNotes steps={steps} sensors={2} />);
    expect(screen.getByRole("note")).toHaveTextContent("Each foot's strides are known and shown");
  });
});

describe("a flag on every step of the walk", () => {
  it("is said once too (weak_anchor on a whole 2-sensor walk), a single step keeps its flags", () => {
    const walk = steps.map((s) => ({ ...s, flags: ["weak_anchor", ...s.flags.filter((f) => f !== u)] }));
    render(
      <>
        <SessionFlagNotes steps={walk} sensors={2} />
        <StepsTable steps={walk} />
      </>,
    );
    expect(screen.getByText(/^Every step: 2-sensor estimate without a standing start/)).toBeInTheDocument();
    const rows = within(screen.getByRole("table")).getAllByRole("row").slice(1);
    expect(rows.map((r) => r.lastElementChild?.textContent)).toEqual([
      "first step of a walking bout (gait initiation)",
      "–",
      "–",
      "taken while turning",
    ]);
  });
  it("one step alone has no session-wide flag", () => {
    const one = steps.slice(1, 2).map((s) => ({ ...s, flags: ["turning"] }));
    const { container } = render(<SessionFlagNotes steps={one} sensors={2} />);
    expect(container).toBeEmptyDOMElement();
  });
});
