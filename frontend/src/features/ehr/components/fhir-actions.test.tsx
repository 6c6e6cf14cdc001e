import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { FhirActions } from "./fhir-actions";

const me = (role: string) => ({ id: "u1", email: "x@y.test", display_name: "X", role, clinic_id: "c1" });

function api(
  role: string,
  push: () => Response,
  bundle: () => Response = () => jsonResponse({ resourceType: "Bundle" }),
  configured = true,
) {
  const calls: string[] = [];
  mockFetch((input) => {
    const request = input instanceof Request ? input : new Request(new URL(String(input), "http://localhost"));
    const path = new URL(request.url).pathname;
    calls.push(`${request.method} ${path}`);
    if (path === "/api/v1/auth/me") return Promise.resolve(jsonResponse(me(role)));
    if (path === "/api/v1/ehr/status") return Promise.resolve(jsonResponse({ configured }));
    return Promise.resolve(path.endsWith("/fhir") ? bundle() : push());
  });
  return calls;
}

/** The file a click on a download link saved: its name and the object URL's bytes. */
function catchDownloads() {
  const saved: string[] = [];
  URL.createObjectURL = () => "blob:fhir";
  URL.revokeObjectURL = () => undefined;
  HTMLAnchorElement.prototype.click = function click(this: HTMLAnchorElement) {
    saved.push(this.download);
  };
  return saved;
}

describe("FhirActions", () => {
  it("exports the visit's FHIR Bundle and sends the patient's results to the EHR", async () => {
    const calls = api("clinician", () =>
      jsonResponse({ fhir_base_url: "https://ehr.example/fhir", status_code: 200, entries: 12, created: 0 }),
    );
    const saved = catchDownloads();
    renderWithProviders(<FhirActions patientId="p1" visitId="v1" />);
    await userEvent.click(await screen.findByRole("button", { name: "Export this visit (FHIR)" }));
    expect(await screen.findByText(/^Saved gaitlab-visit-v1\.fhir\.json/)).toBeInTheDocument();
    expect(saved).toEqual(["gaitlab-visit-v1.fhir.json"]);
    expect(calls).toContain("GET /api/v1/visits/v1/fhir");
    await userEvent.click(screen.getByRole("button", { name: "Send the patient's results to the EHR" }));
    expect(
      await screen.findByText("Sent to https://ehr.example/fhir: 12 entries, none new (it had them already)."),
    ).toBeInTheDocument();
    expect(calls).toContain("POST /api/v1/patients/p1/fhir/push");
  });

  it("says why nothing was sent (no EHR configured), with the API's message", async () => {
    api("admin", () =>
      jsonResponse({ error: "ehr_not_configured", detail: "no EHR is configured (set EHR_FHIR_BASE_URL)" }, 503),
    );
    renderWithProviders(<FhirActions patientId="p1" />);
    await screen.findByRole("button", { name: "Export all visits (FHIR)" });
    await userEvent.click(screen.getByRole("button", { name: "Send the patient's results to the EHR" }));
    const alert = await screen.findByRole("alert");
    expect(alert).toHaveTextContent("no EHR is configured (set EHR_FHIR_BASE_URL)");
    // what a clinician can do about it, not only the server's variable
    expect(alert).toHaveTextContent("No EHR is connected to this GaitLab yet: ask your GaitLab administrator");
    expect(alert).toHaveTextContent("export the FHIR file above");
  });

  it("disables the push with the reason when the server has no EHR (newuser2 item 10)", async () => {
    const calls = api("clinician", () => jsonResponse({}), undefined, false);
    renderWithProviders(<FhirActions patientId="p1" visitId="v1" />);
    const send = await screen.findByRole("button", { name: "Send the patient's results to the EHR" });
    await waitFor(() => expect(send).toBeDisabled());
    expect(send).toHaveAccessibleDescription(/No EHR is connected to this GaitLab yet: ask your GaitLab administrator/);
    expect(screen.queryByText(/EHR_FHIR_BASE_URL/)).not.toBeInTheDocument(); // no operator's variable
    expect(screen.getByRole("button", { name: "Export this visit (FHIR)" })).toBeEnabled();
    expect(calls).not.toContain("POST /api/v1/patients/p1/fhir/push");
  });

  it("gives no EHR hint when the 503 is a busy database", async () => {
    api("admin", () =>
      jsonResponse(
        { error: "service_unavailable", detail: "the database is busy (no free connection); retry in a moment" },
        503,
      ),
    );
    renderWithProviders(<FhirActions patientId="p1" />);
    await userEvent.click(await screen.findByRole("button", { name: "Send the patient's results to the EHR" }));
    const alert = await screen.findByRole("alert");
    expect(alert).toHaveTextContent("the database is busy");
    expect(alert).not.toHaveTextContent("No EHR is connected");
  });

  it("does not save an error as the export: a visit without a finished analysis is named", async () => {
    const saved = catchDownloads();
    api(
      "clinician",
      () => jsonResponse({}),
      () => jsonResponse({ error: "not_done", detail: "visit v1 has no finished analysis yet" }, 409),
    );
    renderWithProviders(<FhirActions patientId="p1" visitId="v1" />);
    await userEvent.click(await screen.findByRole("button", { name: "Export this visit (FHIR)" }));
    expect(await screen.findByRole("alert")).toHaveTextContent("visit v1 has no finished analysis yet");
    expect(saved).toEqual([]);
  });

  it("shows the status, not a proxy's page, when the export fails without the API's error", async () => {
    const saved = catchDownloads();
    const calls = api(
      "clinician",
      () => jsonResponse({}),
      () => new Response("<html>Bad gateway</html>", { status: 502, headers: { "Content-Type": "text/html" } }),
    );
    renderWithProviders(<FhirActions patientId="p1" />);
    await userEvent.click(await screen.findByRole("button", { name: "Export all visits (FHIR)" }));
    const alert = await screen.findByRole("alert");
    expect(alert).toHaveTextContent("The server answered 502");
    expect(alert).not.toHaveTextContent("Bad gateway");
    expect(saved).toEqual([]);
    expect(calls).toContain("GET /api/v1/patients/p1/fhir");
  });

  it("is not offered to viewers", async () => {
    const calls = api("viewer", () => jsonResponse({}));
    const { queryClient } = renderWithProviders(<FhirActions patientId="p1" />);
    await waitFor(() => expect(queryClient.getQueryData(["auth", "me"]) ?? calls.length).toBeTruthy());
    await waitFor(() => expect(queryClient.isFetching()).toBe(0));
    expect(calls).toEqual(["GET /api/v1/auth/me"]);
    expect(screen.queryByRole("button", { name: /Export/ })).not.toBeInTheDocument();
  });
});
