import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { PatientList } from "./patient-list";

const ADA = {
  id: "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21",
  mrn: "MRN-000123",
  name: "Ada Example",
  sex: "female",
  created_at: "2026-01-01T00:00:00Z",
  updated_at: "2026-01-01T00:00:00Z",
  last_visit_at: null,
  step_length_trend: null,
};

function page(items: unknown[]) {
  return { items, total: items.length, limit: 20, offset: 0 };
}

describe("PatientList", () => {
  it("lists with a plain GET and searches with a POST body, never the search text in the URL", async () => {
    const calls: { method: string; url: string; body: unknown }[] = [];
    document.cookie = "gaitlab_csrf=tok";
    mockFetch(async (request) => {
      const body: unknown = request.method === "POST" ? await request.json() : null;
      calls.push({ method: request.method, url: request.url, body });
      if (request.method === "POST") expect(request.headers.get("X-CSRF-Token")).toBe("tok");
      return jsonResponse(page(request.method === "POST" ? [ADA] : []));
    });
    renderWithProviders(<PatientList />);
    expect(await screen.findByText("No patients match.")).toBeInTheDocument();
    const list = calls[0];
    expect(list?.method).toBe("GET");
    expect(new URL(list?.url ?? "").pathname).toBe("/api/v1/patients");
    expect(new URL(list?.url ?? "").searchParams.has("q")).toBe(false);

    await userEvent.type(screen.getByLabelText("Search by name or MRN"), "Ada");
    expect(await screen.findByRole("link", { name: "Ada Example" })).toBeInTheDocument();
    await waitFor(() => {
      expect(calls.some((c) => c.method === "POST")).toBe(true);
    });
    const search = calls.find((c) => c.method === "POST");
    expect(new URL(search?.url ?? "").pathname).toBe("/api/v1/patients/search");
    expect(new URL(search?.url ?? "").search).toBe("");
    expect(search?.body).toEqual({ q: "Ada", page: 1, page_size: 20 });
    expect(calls.every((c) => !c.url.includes("Ada"))).toBe(true);
    document.cookie = "gaitlab_csrf=; expires=Thu, 01 Jan 1970 00:00:00 GMT";
  });
});
