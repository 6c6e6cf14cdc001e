import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { UploadWizard } from "./upload-wizard";

const sensor = (name: string) => ({
  name,
  proposed_location: name,
  proposed_from: "file" as const,
  remembered_location: null,
  device_id: null,
  n_samples: 6000,
});

const RECORDING = {
  id: "r1",
  visit_id: "v1",
  sha256: "ab",
  size_bytes: 1000,
  filename: "HuGaDB_v1_walking_01_00.txt",
  format: "hugadb",
  sample_rate_hz: 58,
  duration_s: 103,
  sensors: [sensor("left_shank"), sensor("right_shank")],
  device_ids: {},
  warnings: [],
  import_details: [],
  uploaded_by: null,
  uploaded_at: "2026-12-24T14:45:00Z",
};

function api(recording: typeof RECORDING) {
  mockFetch((request) => {
    const path = new URL(request.url).pathname;
    if (path === "/api/v1/recordings/r1") return Promise.resolve(jsonResponse(recording));
    if (path === "/api/v1/recordings/r1/analyses") return Promise.resolve(jsonResponse({ items: [] }));
    return Promise.resolve(jsonResponse({ items: [] }));
  });
}

describe("UploadWizard after a reload", () => {
  it("returns to the uploaded recording's sensors step (its id is in the address), saying it is already uploaded", async () => {
    api(RECORDING);
    renderWithProviders(<UploadWizard visitId="v1" />, { route: "/visits/v1/upload?recording=r1" });
    expect(
      await screen.findByText(/HuGaDB_v1_walking_01_00\.txt is already uploaded to this visit: confirm its sensors below/),
    ).toBeInTheDocument();
    expect(screen.getByRole("heading", { name: /3\. Sensors found/ })).toBeInTheDocument();
    expect(screen.getByRole("button", { name: "Start the analysis" })).toBeEnabled();
  });

  it("does not resume another visit's recording", async () => {
    api({ ...RECORDING, visit_id: "v2" });
    renderWithProviders(<UploadWizard visitId="v1" />, { route: "/visits/v1/upload?recording=r1" });
    expect(await screen.findByRole("heading", { name: "1. Recording files" })).toBeInTheDocument();
    await new Promise((r) => setTimeout(r, 200));
    expect(screen.queryByRole("heading", { name: /3\. Sensors found/ })).not.toBeInTheDocument();
  });
});
