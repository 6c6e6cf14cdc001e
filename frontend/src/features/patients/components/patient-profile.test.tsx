import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { fmtStored } from "@/lib/format";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { PatientProfile } from "./patient-profile";

const PATIENT = {
  id: "p1",
  mrn: "NU2-001",
  name: "Frida Zeller",
  sex: "female" as const,
  birth_date: null,
  height_m: 1.725,
  shank_left_m: 0.43,
  shank_right_m: 0.4,
  thigh_left_m: null,
  thigh_right_m: null,
  diagnosis: null,
  notes: null,
  created_at: "2026-01-01T00:00:00Z",
  updated_at: "2026-01-01T00:00:00Z",
};

describe("PatientProfile (newuser2 item 13)", () => {
  it("shows the lengths as stored, to the millimetre", async () => {
    mockFetch(() => Promise.resolve(jsonResponse({ id: "u1", email: "x@y.test", display_name: "X", role: "clinician", clinic_id: "c1" })));
    renderWithProviders(<PatientProfile patient={PATIENT} />);
    expect(await screen.findByText("1.725 m")).toBeInTheDocument(); // not "1.73 m"
    expect(screen.getByText("0.43 m / 0.40 m")).toBeInTheDocument();
  });
  it("fmtStored keeps the typed decimals, two at least", () => {
    expect(fmtStored(1.725)).toBe("1.725");
    expect(fmtStored(1.7)).toBe("1.70");
    expect(fmtStored(2)).toBe("2.00");
    expect(fmtStored(0.4251)).toBe("0.425");
    expect(fmtStored(null)).toBe("–");
  });
});
