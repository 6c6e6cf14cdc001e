import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { VisitHeader } from "./pages";

const PATIENT = "9a1f0c5e-8a43-4d3a-9a57-0d4f9e6c1a11";
const VISIT = "8b2f0c5e-8a43-4d3a-9a57-0d4f9e6c1a22";

describe("VisitHeader (visit and upload pages)", () => {
  it("links to the patient by name and MRN, not as 'the patient'", async () => {
    mockFetch((request) => {
      const path = new URL(request.url).pathname;
      if (path === `/api/v1/visits/${VISIT}`)
        return Promise.resolve(
          jsonResponse({ id: VISIT, patient_id: PATIENT, visit_at: "2026-11-03T10:15:00+00:00", test: "straight_walk", condition: "medication ON" }),
        );
      if (path === `/api/v1/patients/${PATIENT}`) return Promise.resolve(jsonResponse({ id: PATIENT, name: "Nora Newuser", mrn: "NU-0001" }));
      return Promise.resolve(jsonResponse({ error: "not_found", detail: "no" }, 404));
    });
    renderWithProviders(<VisitHeader visitId={VISIT} suffix="Upload" />);
    const link = await screen.findByRole("link", { name: "Nora Newuser (MRN NU-0001)" });
    expect(link).toHaveAttribute("href", `/patients/${PATIENT}`);
    expect(link.closest("p")).toHaveTextContent("straight walk · medication ON · Nora Newuser (MRN NU-0001)");
  });
});
