import { screen, waitFor, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import type { HealthOut } from "../api/get-health";
import { HealthPanel } from "./health-panel";

const healthy: HealthOut = {
  status: "ok",
  version: "1.4.2",
  database: { reachable: true, migration_head: "0007_gait_cycles", migration_current: "0007_gait_cycles" },
};

/** The <dd> that belongs to the <dt> with this label. */
function valueOf(label: string): HTMLElement {
  const dt = screen.getByText(label, { selector: "dt" });
  const dd = dt.nextElementSibling;
  if (!(dd instanceof HTMLElement)) throw new Error(`no value for ${label}`);
  return dd;
}

describe("HealthPanel", () => {
  it("shows a spinner while /api/health is loading", async () => {
    let respond: (response: Response) => void = () => undefined;
    mockFetch(
      () =>
        new Promise<Response>((resolve) => {
          respond = resolve;
        }),
    );

    renderWithProviders(<HealthPanel />);

    const spinner = screen.getByRole("status");
    expect(spinner).toHaveTextContent("Checking system status…");
    expect(screen.getByRole("region", { name: "System status" })).toHaveAttribute("aria-busy", "true");
    expect(screen.queryByText("Version")).not.toBeInTheDocument();

    respond(jsonResponse(healthy));

    await screen.findByText("1.4.2");
    expect(screen.queryByRole("status")).not.toBeInTheDocument();
  });

  it("renders version, database 'up' and migration head from the API response", async () => {
    const fetchMock = mockFetch(() => Promise.resolve(jsonResponse(healthy)));

    renderWithProviders(<HealthPanel />);

    expect(await screen.findByText("1.4.2")).toBeInTheDocument();
    expect(valueOf("Version")).toHaveTextContent("1.4.2");
    expect(valueOf("Database")).toHaveTextContent(/^up$/);
    expect(valueOf("Migration head")).toHaveTextContent("0007_gait_cycles");
    expect(valueOf("Overall")).toHaveTextContent("ok");
    expect(screen.queryByText("(not at head)")).not.toBeInTheDocument();

    expect(fetchMock).toHaveBeenCalledTimes(1);
    const request = fetchMock.mock.calls[0]?.[0];
    expect(request).toBeInstanceOf(Request);
    expect(request?.method).toBe("GET");
    expect(new URL(request?.url ?? "").pathname).toBe("/api/health");
  });

  it("renders 'down' from the 503 'degraded' HealthOut the back end sends when the database is unreachable", async () => {
    mockFetch(() =>
      Promise.resolve(
        jsonResponse({
          status: "degraded",
          version: "1.4.2",
          database: { reachable: false, migration_head: "0007_gait_cycles", migration_current: null },
        } satisfies HealthOut, 503),
      ),
    );

    renderWithProviders(<HealthPanel />);

    await screen.findByText("1.4.2");
    expect(valueOf("Database")).toHaveTextContent(/^down$/);
    expect(valueOf("Overall")).toHaveTextContent("degraded");
    expect(valueOf("Current migration")).toHaveTextContent("none");
    expect(screen.queryByRole("alert")).not.toBeInTheDocument();
  });

  it("flags a reachable database that is not migrated to head", async () => {
    mockFetch(() =>
      Promise.resolve(
        jsonResponse(
          {
            status: "degraded",
            version: "1.4.2",
            database: { reachable: true, migration_head: "0007_gait_cycles", migration_current: "0006_visits" },
          } satisfies HealthOut,
          503,
        ),
      ),
    );

    renderWithProviders(<HealthPanel />);

    await screen.findByText("1.4.2");
    expect(valueOf("Database")).toHaveTextContent(/^up$/);
    expect(valueOf("Current migration")).toHaveTextContent("0006_visits (not at head)");
  });

  it("renders the API error detail on a 503 with the error shape, without retrying", async () => {
    const fetchMock = mockFetch(() =>
      Promise.resolve(
        jsonResponse({ error: "database_unavailable", detail: "The database is not reachable." }, 503),
      ),
    );

    renderWithProviders(<HealthPanel />);

    const alert = await screen.findByRole("alert");
    expect(alert).toHaveTextContent("System status is unavailable");
    expect(alert).toHaveTextContent("The database is not reachable.");
    expect(within(alert).getByText("database_unavailable")).toBeInTheDocument();
    expect(screen.queryByRole("status")).not.toBeInTheDocument();
    expect(screen.queryByText("Version")).not.toBeInTheDocument();
    expect(fetchMock).toHaveBeenCalledTimes(1);
  });

  it("refetches when Refresh is pressed", async () => {
    const fetchMock = mockFetch(() => Promise.resolve(jsonResponse(healthy)));
    const user = userEvent.setup();

    renderWithProviders(<HealthPanel />);
    await screen.findByText("1.4.2");

    await user.click(screen.getByRole("button", { name: "Refresh" }));
    await waitFor(() => {
      expect(fetchMock).toHaveBeenCalledTimes(2);
    });
    await screen.findByRole("button", { name: "Refresh" });
  });
});
