import { render, screen } from "@testing-library/react";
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
    mockFetch(() =>
      Promise.resolve(
        jsonResponse({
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
    expect(screen.getByRole("region", { name: "System status" })).toBeInTheDocument();
    expect(await screen.findByText("0.1.0")).toBeInTheDocument();
    expect(document.title).toBe("Overview · GaitLab");
  });

  it("shows a not-found page for unknown addresses", () => {
    renderApp("/nowhere");
    expect(screen.getByRole("heading", { level: 1, name: "Page not found" })).toBeInTheDocument();
    expect(screen.getByRole("link", { name: "Go to the overview" })).toHaveAttribute("href", "/");
  });
});
