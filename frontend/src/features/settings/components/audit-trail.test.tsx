import { screen } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { AuditTrail, verificationText } from "./audit-trail";
import { SettingsView } from "./settings-view";

const ADMIN = { id: "u1", email: "admin@clinic.test", display_name: "Admin", role: "admin", clinic_id: "c1", mfa: true };

const event = (id: number) => ({
  id,
  occurred_at: "2026-12-24T14:45:42Z",
  actor_type: "user",
  actor_id: "u2",
  actor_label: "demo@gaitlab.local",
  action: id % 2 === 0 ? "read" : "create",
  resource: id % 2 === 0 ? "GET /api/v1/patients/{patient_id}" : "POST /api/v1/patients",
  resource_id: null,
  patient_id: null,
  outcome: "success",
  status_code: id % 2 === 0 ? 200 : 201,
  source_ip: "127.0.0.1",
  hash: "ab",
});

describe("AuditTrail (Settings, admins)", () => {
  it("shows the trail newest first a page at a time, links the CSV export and checks the chain", async () => {
    const asked: string[] = [];
    mockFetch((request) => {
      const url = new URL(request.url);
      asked.push(`${url.pathname}${url.search}`);
      if (url.pathname === "/api/v1/auth/me") return Promise.resolve(jsonResponse(ADMIN));
      if (url.pathname === "/api/v1/audit/verify")
        return Promise.resolve(jsonResponse({ ok: true, checked: 30, first_bad_id: null, reason: null }));
      const offset = Number(url.searchParams.get("offset"));
      const ids = offset === 0 ? Array.from({ length: 25 }, (_, i) => 30 - i) : [5, 4, 3, 2, 1];
      return Promise.resolve(jsonResponse({ items: ids.map(event), total: 30, limit: 25, offset }));
    });
    renderWithProviders(<AuditTrail />);
    expect(await screen.findByText("Entries 1–25 of 30, newest first.")).toBeInTheDocument();
    expect(screen.getAllByRole("cell", { name: "POST /api/v1/patients" }).length).toBeGreaterThan(0);
    expect(screen.getAllByRole("cell", { name: "success (201)" }).length).toBeGreaterThan(0);
    expect(screen.getByRole("link", { name: "Download the whole trail (CSV)" })).toHaveAttribute(
      "href",
      "/api/v1/audit/export.csv",
    );
    await userEvent.click(screen.getByRole("button", { name: "Older" }));
    expect(await screen.findByText("Entries 26–30 of 30, newest first.")).toBeInTheDocument();
    expect(screen.getByRole("button", { name: "Older" })).toBeDisabled();
    await userEvent.click(screen.getByRole("button", { name: "Check the trail is intact" }));
    expect(await screen.findByText("The audit trail is intact: 30 entries checked, none changed or missing.")).toBeInTheDocument();
    expect(asked).toContain("/api/v1/audit?limit=25&offset=25");
  });

  it("says where a broken chain starts", () => {
    expect(verificationText({ ok: false, checked: 12, first_bad_id: 7, reason: "hash mismatch" })).toBe(
      "The audit trail cannot be trusted from entry 7 on (hash mismatch): 12 entries checked. Keep the CSV export and tell your GaitLab administrator.",
    );
  });
});

describe("Settings and the audit trail", () => {
  it("gives admins the audit trail the page says every change goes to, and nobody else", async () => {
    for (const role of ["admin", "clinician"]) {
      mockFetch((request) => {
        const path = new URL(request.url).pathname;
        if (path === "/api/v1/auth/me") return Promise.resolve(jsonResponse({ ...ADMIN, role, mfa: role === "admin" }));
        if (path === "/api/v1/audit") return Promise.resolve(jsonResponse({ items: [event(2)], total: 1, limit: 25, offset: 0 }));
        if (path === "/api/v1/settings/trends")
          return Promise.resolve(jsonResponse({ trend_sensors: null, trend_method: "best", min_steps_for_mean: 20 }));
        return Promise.resolve(jsonResponse({ items: [] }));
      });
      const view = renderWithProviders(<SettingsView />);
      if (role === "admin") {
        expect(await screen.findByRole("heading", { name: "Audit trail" })).toBeInTheDocument();
        expect(await screen.findByText("Entries 1–1 of 1, newest first.")).toBeInTheDocument();
      } else {
        expect(await screen.findByRole("note")).toHaveTextContent("Only clinic admins can change settings.");
        expect(screen.queryByRole("heading", { name: "Audit trail" })).not.toBeInTheDocument();
      }
      view.unmount();
    }
  });
});
