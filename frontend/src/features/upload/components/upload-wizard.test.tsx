import { screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import type { RecordingUpload } from "../api/upload";
import { SensorsStep } from "./upload-wizard";

const sensor = (name: string, proposed: string | null) => ({
  name,
  proposed_location: proposed,
  proposed_from: proposed === null ? null : ("file" as const),
  remembered_location: null,
  device_id: null,
  n_samples: 6000,
});

const UPLOAD = {
  duplicate: false,
  analysis: null,
  recording: {
    id: "r1",
    visit_id: "v1",
    sha256: "ab",
    size_bytes: 1000,
    filename: "trial.csv.gz",
    format: "wide_csv",
    sample_rate_hz: 128,
    duration_s: 60,
    sensors: [
      sensor("left_shank", "left_shank"),
      sensor("right_shank", "right_shank"),
      sensor("left_thigh", "left_thigh"),
      sensor("right_thigh", "right_thigh"),
      sensor("lumbar", "lumbar"),
      sensor("chest", null),
    ],
    device_ids: {},
    warnings: [],
    uploaded_by: null,
    uploaded_at: "2026-03-01T10:00:00Z",
  },
} as unknown as RecordingUpload;

describe("SensorsStep", () => {
  it("proposes the lumbar sensor as the pelvis, says what it is for, and sends it in the mapping", async () => {
    const bodies: unknown[] = [];
    mockFetch(async (request) => {
      if (request.method === "POST") {
        bodies.push(await request.json());
        return jsonResponse({ id: "a1", recording_id: "r1", status: "queued", progress: 0 }, 202);
      }
      return jsonResponse({ id: "a1", recording_id: "r1", status: "queued", progress: 0 });
    });
    const user = userEvent.setup();
    renderWithProviders(<SensorsStep upload={UPLOAD} visitId="v1" onAnotherFile={() => undefined} />);
    expect(screen.getByLabelText("Location of lumbar")).toHaveValue("pelvis");
    expect(screen.getByText(/^Pelvis \(lumbar \/ sacrum\): optional, one sensor\./)).toBeInTheDocument();
    await user.click(screen.getByRole("button", { name: "Start the analysis" }));
    await screen.findByRole("heading", { name: "5. Analysis" });
    expect(bodies).toHaveLength(1);
    expect(bodies[0]).toMatchObject({
      sensors: 4,
      mapping: {
        left_shank: "left_shank",
        right_shank: "right_shank",
        left_thigh: "left_thigh",
        right_thigh: "right_thigh",
        lumbar: "lumbar",
        chest: null,
      },
    });
  });

  it("says nothing of the pelvis for a recording without a pelvis sensor, and where HuGaDB's locations come from", async () => {
    mockFetch(() => Promise.resolve(jsonResponse({}, 500)));
    const hugadb = {
      ...UPLOAD,
      recording: {
        ...UPLOAD.recording,
        format: "hugadb",
        sensors: ["left_shank", "right_shank", "left_thigh", "right_thigh", "left_foot", "right_foot"].map((n) => sensor(n, n)),
      },
    } as unknown as RecordingUpload;
    const user = userEvent.setup();
    renderWithProviders(<SensorsStep upload={hugadb} visitId="v1" onAnotherFile={() => undefined} />);
    expect(screen.queryByText(/optional, one sensor/)).not.toBeInTheDocument();
    expect(screen.queryByText("named in the file")).not.toBeInTheDocument();
    expect(screen.getAllByText("from the column positions of the HuGaDB format").length).toBeGreaterThan(0);
    // choosing the pelvis for a sensor brings the paragraph that says what it is for
    await user.selectOptions(screen.getByLabelText("Location of left_foot"), "pelvis");
    expect(screen.getByText(/optional, one sensor/)).toBeInTheDocument();
  });

  it("refuses a second sensor on the pelvis before anything is sent", async () => {
    const user = userEvent.setup();
    mockFetch(() => Promise.resolve(jsonResponse({}, 500)));
    renderWithProviders(<SensorsStep upload={UPLOAD} visitId="v1" onAnotherFile={() => undefined} />);
    await user.selectOptions(screen.getByLabelText("Location of chest"), "pelvis");
    expect(screen.getByRole("alert")).toHaveTextContent(
      "Each location can be given to one sensor only: pelvis is used twice.",
    );
    expect(screen.getByRole("button", { name: "Start the analysis" })).toBeDisabled();
  });

  it("says on its last step when freezing of gait was detected, with a link to the session", async () => {
    mockFetch(async (request) => {
      const path = new URL(request.url).pathname;
      if (request.method === "POST") {
        await request.json();
        return jsonResponse({ id: "a1", recording_id: "r1", status: "queued", progress: 0 }, 202);
      }
      if (path === "/api/v1/analyses/a1/result") {
        return jsonResponse({
          freezing: { n_episodes: 3, percent_time_frozen: 50.71, mean_duration_s: 4, longest_duration_s: 9, episodes: [] },
        });
      }
      return jsonResponse({ id: "a1", recording_id: "r1", status: "done", progress: 1 });
    });
    const user = userEvent.setup();
    renderWithProviders(<SensorsStep upload={UPLOAD} visitId="v1" onAnotherFile={() => undefined} />);
    await user.click(screen.getByRole("button", { name: "Start the analysis" }));
    const note = await screen.findByRole("note");
    expect(note).toHaveTextContent("Freezing of gait detected: 3 episodes, 50.7 % of the recording frozen.");
    expect(within(note).getByRole("link", { name: "See the episodes in the session" })).toHaveAttribute(
      "href",
      "/analyses/a1",
    );
  });
});
