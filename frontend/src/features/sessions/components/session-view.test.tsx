import { screen, waitFor } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { SessionView } from "./session-view";

const ANALYSIS = {
  id: "a1",
  recording_id: "r1",
  sensors: 3,
  thigh: "left",
  method: "best",
  algorithm_version: "gaitcore",
  parameters: {},
  status: "failed",
  error: "not walking-like",
  progress: 1,
  attempts: 1,
  created_at: "2026-03-01T10:05:00Z",
  started_at: null,
  finished_at: null,
};

describe("SessionView", () => {
  it("names the patient, the visit date and the condition in the heading, beside the configuration", async () => {
    mockFetch((request) => {
      const path = new URL(request.url).pathname;
      const bodies: Record<string, unknown> = {
        "/api/v1/analyses/a1": ANALYSIS,
        "/api/v1/recordings/r1": {
          id: "r1",
          visit_id: "v1",
          filename: "walk.csv",
          duration_s: 60,
          sample_rate_hz: 100,
          uploaded_at: "2026-03-01T10:00:00Z",
        },
        "/api/v1/visits/v1": { id: "v1", patient_id: "p1", visit_at: "2026-03-01T09:30:00Z", condition: "medication OFF", test: "straight_walk" },
        "/api/v1/patients/p1": { id: "p1", name: "Ada Example", mrn: "MRN-1", sex: "female" },
        "/api/v1/recordings/r1/analyses": { items: [ANALYSIS] },
      };
      return Promise.resolve(path in bodies ? jsonResponse(bodies[path]) : jsonResponse({ detail: path }, 404));
    });
    renderWithProviders(<SessionView analysisId="a1" />);
    const heading = await screen.findByRole("heading", { level: 1 });
    await waitFor(() => expect(heading).toHaveTextContent("Ada Example"));
    expect(heading).toHaveTextContent(/^Session · 3 sensors \(left thigh\) · improved estimator — Ada Example · .*2026.* · medication OFF$/);
    // the patient's page is one link away, not only through the visit (newuser2 item 19)
    expect(await screen.findByRole("link", { name: "Ada Example's page" })).toHaveAttribute("href", "/patients/p1");
    expect(screen.getByRole("link", { name: "the visit" })).toHaveAttribute("href", "/visits/v1");
  });
});
