import { screen, waitFor, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { SettingsView } from "./settings-view";

const sensor = {
  device_id: "EB:94:2C:ED:94:72",
  location: "left_shank",
  updated_by: null,
  updated_at: "2026-03-01T10:00:00+00:00",
};
const me = (role: string) => ({
  id: "0b5f9c5e-8a43-4d3a-9a57-0d4f9e6c1a11",
  clinic_id: "6a1f3b0e-2f6d-4a57-8b38-5a3c0f0e7d21",
  email: `${role}@clinic.test`,
  display_name: role,
  role,
  mfa: role === "admin",
});
const template = {
  id: "7b0c7a5e-0000-4000-8000-000000000001",
  name: "Lab wide",
  mapping: { name: "Lab wide", time_column: "t", time_unit: "ms", delimiter: ";", columns: [] },
  created_by: null,
  created_at: "2026-03-01T10:00:00+00:00",
  updated_at: "2026-03-01T10:00:00+00:00",
};

describe("SettingsView", () => {
  it("lists the sensors and templates, and saves a sensor under its normalised id", async () => {
    const calls: { method: string; url: string; body: string }[] = [];
    mockFetch(async (request) => {
      calls.push({ method: request.method, url: request.url, body: await request.clone().text() });
      if (request.url.endsWith("/api/v1/auth/me")) return jsonResponse(me("admin"));
      if (request.url.endsWith("/api/v1/settings/sensors")) return jsonResponse({ items: [sensor] });
      if (request.url.endsWith("/api/v1/settings/column-templates")) return jsonResponse({ items: [template] });
      if (request.method === "PUT") return jsonResponse({ ...sensor, device_id: "C8:1F:3D:2E:1A:07" });
      return jsonResponse({ error: "not_found", detail: "no" }, 404);
    });
    renderWithProviders(<SettingsView />);

    expect(await screen.findByText("EB:94:2C:ED:94:72", { selector: "code" })).toBeInTheDocument();
    expect(screen.getByLabelText("Location of EB:94:2C:ED:94:72")).toHaveValue("left_shank");
    expect(await screen.findByText("Lab wide", { selector: "strong" })).toBeInTheDocument();
    expect(screen.getByText("0 sensors () · time: t (ms) · ';'")).toBeInTheDocument();

    const user = userEvent.setup();
    const form = screen.getByRole("form", { name: "Add a sensor" });
    await user.type(within(form).getByLabelText("Device MAC or serial"), "c81f3d2e1a07");
    await user.selectOptions(within(form).getByLabelText("Location"), "right_shank");
    await user.click(within(form).getByRole("button", { name: "Save the sensor" }));
    await waitFor(() => {
      expect(calls.some((c) => c.method === "PUT")).toBe(true);
    });
    const put = calls.find((c) => c.method === "PUT");
    expect(put?.url).toContain("/api/v1/settings/sensors/C8%3A1F%3A3D%3A2E%3A1A%3A07");
    expect(JSON.parse(put?.body ?? "{}")).toEqual({ location: "right_shank" });
  }, 20_000); // the template form's table of selects makes this page slow to render in jsdom

  it("shows the API's message when a template's mapping is invalid", async () => {
    mockFetch((request) => {
      if (request.url.endsWith("/api/v1/auth/me")) return Promise.resolve(jsonResponse(me("admin")));
      if (request.method === "POST") {
        return Promise.resolve(
          jsonResponse(
            { error: "validation_error", detail: "body.mapping: mapping 'Broken': location left_shank lacks gyr_z" },
            422,
          ),
        );
      }
      return Promise.resolve(jsonResponse({ items: [] }));
    });
    renderWithProviders(<SettingsView />);
    const user = userEvent.setup();
    const form = await screen.findByRole("form", { name: "New column template" });
    await user.type(within(form).getByLabelText("Template name"), "Broken");
    await user.click(within(form).getByRole("button", { name: "Save the template" }));
    expect(await screen.findByText("body.mapping: mapping 'Broken': location left_shank lacks gyr_z")).toBeInTheDocument();
  }, 20_000);

  it("builds the template from a form filled from a sample file, with a preview of its first rows", async () => {
    const posted: unknown[] = [];
    mockFetch(async (request) => {
      if (request.url.endsWith("/api/v1/auth/me")) return jsonResponse(me("admin"));
      if (request.method === "POST") {
        posted.push(await request.json());
        return jsonResponse({ ...template, name: "Lab" }, 201);
      }
      return jsonResponse({ items: [] });
    });
    renderWithProviders(<SettingsView />);
    const user = userEvent.setup();
    const form = await screen.findByRole("form", { name: "New column template" });
    expect(within(form).queryByLabelText("Mapping (JSON)")).not.toBeInTheDocument();
    await user.type(within(form).getByLabelText("Template name"), "Lab");
    const axes = ["ax", "ay", "az", "gx", "gy", "gz"];
    const header = ["time", ...["l", "r"].flatMap((s) => axes.map((a) => `imu_ankle_${s}_${a}`)), "freeze_label"];
    const rows = [0, 1, 2, 3, 4, 5, 6].map((i) => [String(i / 128), ...header.slice(1).map(() => "0.5")].join(","));
    const sample = new File([[header.join(","), ...rows].join("\n")], "trial.csv", { type: "text/csv" });
    await user.upload(within(form).getByLabelText(/^Sample file/), sample);
    const preview = await within(form).findByRole("table", { name: "First rows of trial.csv (14 columns)" });
    expect(within(preview).getAllByRole("row")).toHaveLength(6); // the header and five rows
    expect(within(form).getByLabelText("Time column")).toHaveValue("time");
    expect(within(form).getByLabelText("Sensor of row 1")).toHaveValue("left_shank");
    expect(within(form).getByLabelText("Sensor of row 12")).toHaveValue("right_shank");
    // the file's gyroscope is in °/s: one row changed by hand
    await user.selectOptions(within(form).getByLabelText("Unit of row 4"), "dps");
    await user.click(within(form).getByRole("button", { name: "Save the template" }));
    await waitFor(() => expect(posted).toHaveLength(1));
    const body = posted[0] as { name: string; mapping: { time_column: string; columns: { column: string; unit: string }[] } };
    expect(body.name).toBe("Lab");
    expect(body.mapping.time_column).toBe("time");
    expect(body.mapping.columns).toHaveLength(12);
    expect(body.mapping.columns[3]).toEqual({ column: "imu_ankle_l_gx", location: "left_shank", quantity: "gyr", axis: "x", unit: "dps" });
  }, 20_000);

  it("names what the form still lacks before sending it", async () => {
    const fetchMock = mockFetch((request) =>
      Promise.resolve(jsonResponse(request.url.endsWith("/api/v1/auth/me") ? me("admin") : { items: [] })),
    );
    renderWithProviders(<SettingsView />);
    const user = userEvent.setup();
    const form = await screen.findByRole("form", { name: "New column template" });
    await user.type(within(form).getByLabelText("Template name"), "X");
    await user.click(within(form).getByRole("button", { name: "Remove row 1" }));
    await user.click(within(form).getByRole("button", { name: "Save the template" }));
    expect(await within(form).findByRole("alert")).toHaveTextContent("left_shank needs all six columns: acc_x missing.");
    expect(fetchMock.mock.calls.every(([r]) => r.method === "GET")).toBe(true);
  }, 20_000);

  it.each(["clinician", "viewer"])("shows a %s the settings read-only, with the reason", async (role) => {
    const fetchMock = mockFetch((request) => {
      if (request.url.endsWith("/api/v1/auth/me")) return Promise.resolve(jsonResponse(me(role)));
      if (request.url.endsWith("/api/v1/settings/sensors")) return Promise.resolve(jsonResponse({ items: [sensor] }));
      return Promise.resolve(jsonResponse({ items: [template] }));
    });
    renderWithProviders(<SettingsView />);

    expect(await screen.findByRole("note")).toHaveTextContent("Only clinic admins can change settings.");
    expect(await screen.findByText("EB:94:2C:ED:94:72", { selector: "code" })).toBeInTheDocument();
    expect(screen.getByRole("cell", { name: "Left shank" })).toBeInTheDocument();
    expect(await screen.findByText("Lab wide", { selector: "strong" })).toBeInTheDocument();
    // no editing controls at all
    expect(screen.queryByRole("form", { name: "Add a sensor" })).not.toBeInTheDocument();
    expect(screen.queryByRole("form", { name: "New column template" })).not.toBeInTheDocument();
    expect(screen.queryByRole("combobox")).not.toBeInTheDocument();
    expect(screen.queryByRole("button")).not.toBeInTheDocument();
    expect(fetchMock.mock.calls.every(([r]) => r.method === "GET")).toBe(true);
  });

  it("offers no editing controls before the role is known", async () => {
    mockFetch((request) =>
      request.url.endsWith("/api/v1/auth/me")
        ? new Promise<Response>(() => undefined)
        : Promise.resolve(jsonResponse({ items: request.url.endsWith("/sensors") ? [sensor] : [] })),
    );
    renderWithProviders(<SettingsView />);
    expect(await screen.findByText("EB:94:2C:ED:94:72", { selector: "code" })).toBeInTheDocument();
    expect(screen.queryByRole("form", { name: "Add a sensor" })).not.toBeInTheDocument();
    expect(screen.queryByRole("note")).not.toBeInTheDocument();
  });

  it("tells an admin signed in without a code what to do, once instead of once per card", async () => {
    const refused = { error: "totp_required", detail: "admin rights need a session opened with a TOTP code" };
    mockFetch((request) =>
      Promise.resolve(
        request.url.endsWith("/api/v1/auth/me") ? jsonResponse({ ...me("admin"), mfa: false }) : jsonResponse(refused, 403),
      ),
    );
    renderWithProviders(<SettingsView />);
    const alert = await screen.findByRole("alert");
    expect(alert).toHaveTextContent("Admin rights need a sign-in with a code");
    expect(within(alert).getByRole("link", { name: "Set up your authenticator" })).toHaveAttribute(
      "href",
      "/account/authenticator",
    );
    expect(screen.getAllByRole("alert")).toHaveLength(1);
    expect(screen.queryByRole("form", { name: "Add a sensor" })).not.toBeInTheDocument();
  });
});
