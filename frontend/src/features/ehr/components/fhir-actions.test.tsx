import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { FhirActions } from "./fhir-actions";

const me = (role: string) => ({ id: "u1", email: "x@y.test", display_name: "X", role, clinic_id: "c1" });

function api(role: string, push: () => Response) {
  const calls: string[] = [];
  mockFetch((request) => {
    const path = new URL(request.url).pathname;
    calls.push(`${request.method} ${path}`);
    return Promise.resolve(path === "/api/v1/auth/me" ? jsonResponse(me(role)) : push());
  });
  return calls;
}

describe("FhirActions", () => {
  it("exports the visit's FHIR Bundle and sends the patient's results to the EHR", async () => {
    const calls = api("clinician", () =>
      jsonResponse({ fhir_base_url: "https://ehr.example/fhir", status_code: 200, entries: 12, created: 0 }),
    );
    renderWithProviders(<FhirActions patientId="p1" visitId="v1" />);
    const link = await screen.findByRole("link", { name: "Export this visit (FHIR)" });
    expect(link).toHaveAttribute("href", "/api/v1/visits/v1/fhir");
    expect(link).toHaveAttribute("download", "gaitlab-visit-v1.fhir.json");
    await userEvent.click(screen.getByRole("button", { name: "Send the patient's results to the EHR" }));
    expect(await screen.findByRole("status")).toHaveTextContent(
      "Sent to https://ehr.example/fhir: 12 entries, none new (it had them already).",
    );
    expect(calls).toContain("POST /api/v1/patients/p1/fhir/push");
  });

  it("says why nothing was sent (no EHR configured), with the API's message", async () => {
    api("admin", () =>
      jsonResponse({ error: "service_unavailable", detail: "no EHR is configured (set EHR_FHIR_BASE_URL)" }, 503),
    );
    renderWithProviders(<FhirActions patientId="p1" />);
    expect(await screen.findByRole("link", { name: "Export all visits (FHIR)" })).toHaveAttribute("href", "/api/v1/patients/p1/fhir");
    await userEvent.click(screen.getByRole("button", { name: "Send the patient's results to the EHR" }));
    expect(await screen.findByRole("alert")).toHaveTextContent("no EHR is configured (set EHR_FHIR_BASE_URL)");
  });

  it("is not offered to viewers", async () => {
    const calls = api("viewer", () => jsonResponse({}));
    const { queryClient } = renderWithProviders(<FhirActions patientId="p1" />);
    await waitFor(() => expect(queryClient.getQueryData(["auth", "me"]) ?? calls.length).toBeTruthy());
    await waitFor(() => expect(queryClient.isFetching()).toBe(0));
    expect(calls).toEqual(["GET /api/v1/auth/me"]);
    expect(screen.queryByRole("link", { name: /Export/ })).not.toBeInTheDocument();
  });
});
