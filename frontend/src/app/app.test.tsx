import { render, screen, within } from "@testing-library/react";
import { createMemoryRouter, RouterProvider } from "react-router";
import { describe, expect, it } from "vitest";
import { createQueryClient } from "@/lib/query-client";
import { jsonResponse, mockFetch } from "@/testing/test-utils";
import { AppProvider } from "./provider";
import { routes } from "./router";

/** The real route table, in a memory router. */
function renderApp(path = "/") {
  const router = createMemoryRouter(routes, { initialEntries: [path] });
  return render(
    <AppProvider queryClient={createQueryClient()}>
      <RouterProvider router={router} />
    </AppProvider>,
  );
}

describe("App shell", () => {
  it("renders the GaitLab header, navigation and main landmark with the status panel", async () => {
    mockFetch((request) =>
      Promise.resolve(
        new URL(request.url).pathname === "/api/v1/auth/me"
          ? jsonResponse({ id: "u1", email: "c@x.test", display_name: "Dr Example", role: "clinician" })
          : jsonResponse({
              status: "ok",
              version: "0.1.0",
              database: { reachable: true, migration_head: "0001", migration_current: "0001" },
            }),
      ),
    );

    renderApp("/");

    expect(screen.getByRole("banner")).toHaveTextContent("GaitLab");
    const nav = screen.getByRole("navigation", { name: "Main" });
    const statusLink = screen.getByRole("link", { name: "Status" });
    expect(nav).toContainElement(statusLink);
    expect(statusLink).toHaveAttribute("aria-current", "page");
    expect(screen.getByRole("main")).toContainElement(
      screen.getByRole("heading", { level: 1, name: "Overview" }),
    );
    expect(await screen.findByRole("region", { name: "System status" })).toBeInTheDocument();
    expect(await screen.findByText("0.1.0")).toBeInTheDocument();
    expect(screen.getByRole("link", { name: "Go to the patients" })).toHaveAttribute("href", "/patients");
    expect(document.title).toBe("Overview · GaitLab");
  });

  it("shows a signed-out visitor a sign-in link and no system status (versions, migration hashes)", async () => {
    const asked: string[] = [];
    mockFetch((request) => {
      asked.push(new URL(request.url).pathname);
      return Promise.resolve(jsonResponse({ error: "unauthorized", detail: "sign in first" }, 401));
    });
    renderApp("/");
    expect(await screen.findByRole("link", { name: "Sign in" })).toHaveAttribute("href", "/sign-in");
    expect(screen.queryByRole("region", { name: "System status" })).not.toBeInTheDocument();
    expect(asked).not.toContain("/api/health");
  });

  it("signed out (no session cookie): no failing auth request, no nav links that need a sign-in", async () => {
    document.cookie = "gaitlab_csrf=; expires=Thu, 01 Jan 1970 00:00:00 GMT";
    const fetchMock = mockFetch(() => Promise.resolve(jsonResponse({ error: "unauthorized", detail: "sign in first" }, 401)));
    renderApp("/");
    expect(await screen.findByRole("link", { name: "Sign in" })).toBeInTheDocument();
    expect(fetchMock).not.toHaveBeenCalled();
    const nav = screen.getByRole("navigation", { name: "Main" });
    expect(within(nav).queryByRole("link", { name: "Patients" })).not.toBeInTheDocument();
    expect(within(nav).queryByRole("link", { name: "Settings" })).not.toBeInTheDocument();
    expect(within(nav).getByRole("link", { name: "Status" })).toBeInTheDocument();
  });

  it("a session that has ended (cookie left, 401 answer) is signed out too, nav trimmed", async () => {
    mockFetch(() => Promise.resolve(jsonResponse({ error: "unauthorized", detail: "sign in first" }, 401)));
    renderApp("/");
    expect(await screen.findByRole("link", { name: "Sign in" })).toBeInTheDocument();
    const nav = screen.getByRole("navigation", { name: "Main" });
    expect(within(nav).queryByRole("link", { name: "Patients" })).not.toBeInTheDocument();
  });

  it("shows a not-found page for unknown addresses", () => {
    renderApp("/nowhere");
    expect(screen.getByRole("heading", { level: 1, name: "Page not found" })).toBeInTheDocument();
    expect(screen.getByRole("link", { name: "Go to the overview" })).toHaveAttribute("href", "/");
  });

  it("answers an address whose visit, patient or session id is not an id with a plain 'not found', no actions", async () => {
    const asked: string[] = [];
    mockFetch((request) => {
      const path = new URL(request.url).pathname;
      asked.push(path);
      return Promise.resolve(
        path === "/api/v1/auth/me"
          ? jsonResponse({ id: "u1", email: "c@x.test", display_name: "Dr Example", role: "clinician" })
          : jsonResponse({ error: "validation_error", detail: "path.visit_id: Input should be a valid UUID" }, 422),
      );
    });
    for (const [path, heading] of [
      ["/visits/nope/upload", "Visit not found"],
      ["/visits/nope", "Visit not found"],
      ["/patients/12", "Patient not found"],
      ["/analyses/x", "Session not found"],
    ] as const) {
      const { unmount } = renderApp(path);
      expect(await screen.findByRole("heading", { level: 1, name: heading })).toBeInTheDocument();
      expect(screen.queryByText(/valid UUID/)).not.toBeInTheDocument();
      expect(within(screen.getByRole("main")).queryByRole("button")).not.toBeInTheDocument();
      expect(screen.queryByText(/Upload a recording|Choose the files/i)).not.toBeInTheDocument();
      expect(screen.getByRole("link", { name: "Go to the patients" })).toHaveAttribute("href", "/patients");
      unmount();
    }
    expect(asked.filter((p) => p !== "/api/v1/auth/me")).toEqual([]);
  });

  it("gives the patients page one 'Patients' heading, the list card its own name", async () => {
    mockFetch((request) =>
      Promise.resolve(
        new URL(request.url).pathname === "/api/v1/auth/me"
          ? jsonResponse({ id: "u1", email: "c@x.test", display_name: "Dr Example", role: "clinician" })
          : jsonResponse({ items: [], total: 0, offset: 0, limit: 50 }),
      ),
    );
    renderApp("/patients");
    expect(await screen.findByRole("heading", { level: 1, name: "Patients" })).toBeInTheDocument();
    expect(screen.getAllByRole("heading", { name: "Patients" })).toHaveLength(1);
    expect(screen.getByRole("heading", { level: 2, name: "Find a patient" })).toBeInTheDocument();
  });
});
