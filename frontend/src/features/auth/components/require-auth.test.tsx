import { screen } from "@testing-library/react";
import { Route, Routes } from "react-router";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { RequireAuth, safeNext } from "./require-auth";

function app() {
  return (
    <Routes>
      <Route path="/sign-in" element={<p>sign-in page</p>} />
      <Route
        path="/patients"
        element={
          <RequireAuth>
            <p>secret list</p>
          </RequireAuth>
        }
      />
    </Routes>
  );
}

describe("RequireAuth", () => {
  it("redirects to the sign-in page on a 401", async () => {
    mockFetch(() => Promise.resolve(jsonResponse({ error: "unauthorized", detail: "sign in first" }, 401)));
    renderWithProviders(app(), { route: "/patients" });
    expect(await screen.findByText("sign-in page")).toBeInTheDocument();
    expect(screen.queryByText("secret list")).not.toBeInTheDocument();
  });

  it("shows the page to a signed-in user", async () => {
    mockFetch(() =>
      Promise.resolve(
        jsonResponse({ id: "u", clinic_id: "c", email: "a@b.c", display_name: "A", role: "admin" }),
      ),
    );
    renderWithProviders(app(), { route: "/patients" });
    expect(await screen.findByText("secret list")).toBeInTheDocument();
  });

  it("only follows same-app paths after sign-in", () => {
    expect(safeNext("/patients/1")).toBe("/patients/1");
    expect(safeNext("//evil.example")).toBe("/patients");
    expect(safeNext("https://evil.example")).toBe("/patients");
    expect(safeNext(null)).toBe("/patients");
  });
});
