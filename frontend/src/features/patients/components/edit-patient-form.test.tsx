import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it, vi } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { EditPatientForm } from "./edit-patient-form";

const PATIENT = {
  id: "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21",
  mrn: "MRN-7",
  name: "Ada Example",
  sex: "female" as const,
  birth_date: null,
  height_m: 1.725,
  shank_left_m: 0.43,
  shank_right_m: 0.43,
  thigh_left_m: null,
  thigh_right_m: null,
  diagnosis: null,
  notes: null,
  created_at: "2026-01-01T00:00:00Z",
  updated_at: "2026-01-01T00:00:00Z",
};

async function saveWith(label: string, value: string) {
  const patched: unknown[] = [];
  mockFetch(async (request) => {
    patched.push(await request.json());
    return jsonResponse({ ...PATIENT, shank_left_m: 0.45 });
  });
  const onSaved = vi.fn();
  renderWithProviders(<EditPatientForm patient={PATIENT} onSaved={onSaved} onCancel={() => undefined} />);
  const field = screen.getByLabelText(label);
  await userEvent.clear(field);
  await userEvent.type(field, value);
  await userEvent.click(screen.getByRole("button", { name: "Save changes" }));
  await waitFor(() => {
    expect(onSaved).toHaveBeenCalledTimes(1);
  });
  return { patched, onSaved };
}

describe("EditPatientForm", () => {
  it("says that shank lengths without a thigh length are not used", () => {
    renderWithProviders(<EditPatientForm patient={PATIENT} onSaved={() => undefined} onCancel={() => undefined} />);
    expect(screen.getByRole("status")).toHaveTextContent(
      "The shank lengths are not used without a thigh length: the analysis then estimates all segment lengths from the height.",
    );
  });

  it("offers no re-analysis for a shank change the analyses do not use (no thigh length known)", async () => {
    const { patched, onSaved } = await saveWith("Left shank length, knee to ankle (m)", "0.45");
    expect(patched).toEqual([{ shank_left_m: 0.45 }]);
    expect(onSaved).toHaveBeenCalledWith(false);
  });

  it("offers the re-analysis after a change of height", async () => {
    const { onSaved } = await saveWith("Height (m)", "1.70");
    expect(onSaved).toHaveBeenCalledWith(true);
  });
});
