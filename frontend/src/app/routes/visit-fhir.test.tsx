import { screen, waitFor } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { VisitFhir } from "./pages";

const PATIENT = "9a1f0c5e-8a43-4d3a-9a57-0d4f9e6c1a11";
const VISIT = "8b2f0c5e-8a43-4d3a-9a57-0d4f9e6c1a22";
const RECORDING = "7c3f0c5e-8a43-4d3a-9a57-0d4f9e6c1a33";

function api(analyses: { id: string; status: string }[]) {
  const calls: string[] = [];
  mockFetch((request) => {
    const path = new URL(request.url).pathname;
    calls.push(path);
    if (path === "/api/v1/auth/me")
      return Promise.resolve(jsonResponse({ id: "u1", email: "c@x.test", display_name: "C", role: "clinician", clinic_id: "k" }));
    if (path === `/api/v1/visits/${VISIT}`)
      return Promise.resolve(jsonResponse({ id: VISIT, patient_id: PATIENT, visit_at: "2026-12-21T10:00:00+00:00", test: "straight_walk" }));
    if (path === `/api/v1/visits/${VISIT}/recordings`)
      return Promise.resolve(jsonResponse({ items: [{ id: RECORDING, filename: "walk.csv", sensors: [] }] }));
    if (path === `/api/v1/recordings/${RECORDING}/analyses`) return Promise.resolve(jsonResponse({ items: analyses }));
    return Promise.resolve(jsonResponse({ error: "not_found", detail: "no" }, 404));
  });
  return calls;
}

describe("VisitFhir (the visit page's FHIR card)", () => {
  it("offers no export of a visit without a finished analysis, and says why (the server would answer 409)", async () => {
    const calls = api([]);
    renderWithProviders(<VisitFhir visitId={VISIT} />);
    const button = await screen.findByRole("button", { name: "Export this visit (FHIR)" });
    await waitFor(() => {
      expect(button).toBeDisabled();
    });
    expect(button).toHaveAccessibleDescription(/Nothing to export from this visit yet: it has no finished analysis/);
    expect(calls).not.toContain(`/api/v1/visits/${VISIT}/fhir`);
  });

  it("offers the export once an analysis of the visit is done", async () => {
    api([{ id: "a1", status: "done" }]);
    renderWithProviders(<VisitFhir visitId={VISIT} />);
    const button = await screen.findByRole("button", { name: "Export this visit (FHIR)" });
    await waitFor(() => {
      expect(screen.queryByText(/Nothing to export/)).not.toBeInTheDocument();
    });
    expect(button).toBeEnabled();
  });
});
