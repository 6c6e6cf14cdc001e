import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { VisitRecordings } from "./visit-detail";

const VISIT = "8b2f0c5e-8a43-4d3a-9a57-0d4f9e6c1a22";
const RECORDING = "7c3f0c5e-8a43-4d3a-9a57-0d4f9e6c1a33";

const run = (id: string, created_at: string, body: Record<string, number | null>) => ({
  id,
  recording_id: RECORDING,
  sensors: 2,
  thigh: null,
  method: "best",
  algorithm_version: "gaitcore-0.3.3",
  parameters: { body, mapping: {}, trace_rate_hz: 20 },
  status: "done",
  error: null,
  progress: 1,
  attempts: 1,
  created_at,
  started_at: created_at,
  finished_at: created_at,
});

describe("VisitRecordings", () => {
  it("tells two runs of one configuration apart: when each ran, with which body size, which is the latest", async () => {
    mockFetch((request) => {
      const path = new URL(request.url).pathname;
      if (path === `/api/v1/visits/${VISIT}/recordings`)
        return Promise.resolve(
          jsonResponse({
            items: [
              { id: RECORDING, filename: "walk.csv", format: "canonical", duration_s: 60, sensors: [{}, {}], uploaded_at: "2026-12-24T14:36:00Z" },
            ],
          }),
        );
      if (path === `/api/v1/recordings/${RECORDING}/analyses`)
        return Promise.resolve(
          jsonResponse({
            items: [
              run("a2", "2026-12-24T14:41:25Z", { height_m: 1.725, shank_m: 0.45, thigh_m: 0.46 }),
              run("a1", "2026-12-24T14:37:13Z", { height_m: 1.725, shank_m: null, thigh_m: null }),
            ],
          }),
        );
      return Promise.resolve(jsonResponse({ error: "not_found", detail: "no" }, 404));
    });
    renderWithProviders(<VisitRecordings visitId={VISIT} />);
    const links = await screen.findAllByRole("link", { name: "2 sensors · improved estimator" });
    expect(links).toHaveLength(2);
    const [newer, older] = links.map((l) => l.closest("li"));
    expect(newer).toHaveTextContent(/measured shank 0\.45 m, thigh 0\.46 m · latest of this configuration$/);
    expect(older).toHaveTextContent(/lengths from the height 1\.725 m$/);
    expect(older).not.toHaveTextContent("latest");
  });
});
