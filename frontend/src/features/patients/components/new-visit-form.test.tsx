import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { NewVisitForm } from "./visits";

const visit = (id: string, condition: string | null) => ({
  id,
  patient_id: "p1",
  visit_at: "2026-12-10T10:00:00Z",
  test: "straight_walk",
  condition,
  notes: null,
  created_at: "2026-12-10T10:00:00Z",
});

describe("NewVisitForm", () => {
  it("offers the patient's earlier conditions, as trends compare only visits of the same condition (capitals aside)", async () => {
    mockFetch(() =>
      Promise.resolve(
        jsonResponse({ items: [visit("v1", "ON medication"), visit("v2", " on Medication "), visit("v3", "OFF medication"), visit("v4", null)] }),
      ),
    );
    renderWithProviders(<NewVisitForm patientId="p1" />);
    const field = screen.getByLabelText("Condition (medication, DBS…)");
    expect(
      await screen.findByText(/reuse one of this patient's \(ON medication; OFF medication\)\.$/),
    ).toBeInTheDocument();
    expect(field).toHaveAccessibleDescription(/Trends compare a visit only with visits of the same condition \(the same words, capitals aside\)/);
    const list = document.getElementById(field.getAttribute("list") ?? "");
    expect([...(list?.querySelectorAll("option") ?? [])].map((o) => o.getAttribute("value"))).toEqual([
      "ON medication",
      "OFF medication",
    ]);
  });
});
