import { screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { ReportView } from "./report-view";

const PATIENT_ID = "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21";
const VISIT_AT = "2026-11-03T10:00:00+00:00";

function report() {
  const freezing = {
    percent_time_frozen: 50.7,
    n_episodes: 4,
    total_duration_s: 61,
    analysed_duration_s: 120.3,
    model_version: "fog-hgb2-083cdc75",
  };
  return {
    generated_at: "2026-12-24T10:00:00+00:00",
    generator: "GaitLab test",
    patient: { id: PATIENT_ID, mrn: "MRN-000123", name: "Ada Example", birth_date: null },
    visits: [{ id: "v1", visit_at: VISIT_AT, test: "straight_walk", condition: "medication ON", notes: null }],
    trends: {
      patient_id: PATIENT_ID,
      shown: { trend_sensors: null, trend_method: "best", min_steps_for_mean: 20, label: "the most sensors" },
      visits: [
        { visit_id: "v1", visit_at: VISIT_AT, condition: "medication ON", test: "straight_walk", test_label: "" },
      ],
      analyses: [
        {
          analysis_id: "a1",
          visit_id: "v1",
          config: { sensors: 4, thigh: null, method: "best" },
          config_label: "",
          n_steps_found: 74,
          n_steps_used: 12,
          exclusions: [],
          warnings: [],
          sides_swapped: false,
          reliable: false,
          share_used: 0.16,
          split_unknown: false,
          partial: true,
          freezing,
          length_version: "gaitcore-0.3.3",
          older_version: false,
        },
      ],
      current_length_version: "gaitcore-0.3.3",
      visits_on_older_version: 0,
      metrics: [],
    },
    tables: {
      visits: { columns: ["Date", "Notes"], rows: [{ analysis_id: "a1", cells: ["2026-11-03", ""] }] },
      changes: { columns: [], rows: [] },
      quality: { columns: [], rows: [] },
      freezing: {
        columns: ["Date", "Time frozen (%)", "Episodes", "Recording analysed"],
        rows: [{ analysis_id: "a1", cells: ["2026-11-03", "50.7", "4", "2 min 0 s"] }],
      },
      freezing_notes: ["The detector is not yet validated on patients it was not trained on."],
      shown: "the most sensors",
      notes: [],
    },
    figures: {},
  };
}

describe("ReportView", () => {
  it("gives the freezing of gait per visit with its limits, and says it plainly in the patient version", async () => {
    mockFetch(() => Promise.resolve(jsonResponse(report())));
    renderWithProviders(<ReportView patientId={PATIENT_ID} />);
    expect(await screen.findByTestId("plain-freezing")).toHaveTextContent(
      "4 moments when your feet seemed stuck to the floor (freezing): 51 % of the time of the 2 minutes measured",
    );

    await userEvent.click(screen.getByLabelText("For the clinician"));
    expect(screen.getByRole("heading", { name: "Freezing of gait" })).toBeInTheDocument();
    const table = screen.getByTestId("report-freezing");
    expect(within(table).getByRole("cell", { name: "50.7" })).toBeInTheDocument();
    expect(screen.getByText(/not yet validated on patients/)).toBeInTheDocument();
    // one visible title per table: the caption is for screen readers only
    expect(table.querySelector("caption")).toHaveClass("visually-hidden");
    // the visits table writes dates as the server-built tables do
    expect(screen.getByRole("cell", { name: "2026-11-03 10:00" })).toBeInTheDocument();
  });
});

describe("the patient version's count of visits", () => {
  it("sums up only the visits with a result and says how many have none yet", async () => {
    const base = report();
    const unanalysed = { id: "v2", visit_at: "2026-11-10T10:00:00+00:00", test: "straight_walk", condition: null, notes: null };
    mockFetch(() => Promise.resolve(jsonResponse({ ...base, visits: [...base.visits, unanalysed] })));
    renderWithProviders(<ReportView patientId={PATIENT_ID} />);
    expect(
      await screen.findByText(/This page sums up what they found at 1 visit\. 1 more visit has no result yet\./),
    ).toBeInTheDocument();
    expect(screen.queryByText(/for 2 visits/)).not.toBeInTheDocument();
  });
});
