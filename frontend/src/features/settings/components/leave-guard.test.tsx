import { render, screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { createMemoryRouter, Link, RouterProvider } from "react-router";
import { describe, expect, it } from "vitest";
import { QueryClientProvider } from "@tanstack/react-query";
import { createQueryClient } from "@/lib/query-client";
import { jsonResponse, mockFetch } from "@/testing/test-utils";
import { AddApiClientForm } from "./access-forms";

function renderInDataRouter() {
  const router = createMemoryRouter(
    [
      {
        path: "/settings",
        element: (
          <>
            <Link to="/patients">Patients</Link>
            <AddApiClientForm />
          </>
        ),
      },
      { path: "/patients", element: <h1>Patients page</h1> },
    ],
    { initialEntries: ["/settings"] },
  );
  render(
    <QueryClientProvider client={createQueryClient()}>
      <RouterProvider router={router} />
    </QueryClientProvider>,
  );
}

describe("leaving Settings with a one-time secret (newuser2 item 26)", () => {
  it("asks before leaving while the secret is shown, and leaves freely once it is copied", async () => {
    mockFetch(() =>
      Promise.resolve(
        jsonResponse({ id: "c1", name: "Ward EHR", client_id: "gl_1", client_secret: "s3cr3t", scopes: ["patient/*.read"] }, 201),
      ),
    );
    renderInDataRouter();
    const ui = userEvent.setup();
    await ui.type(screen.getByLabelText("Name of the EHR or integration"), "Ward EHR");
    await ui.click(screen.getByRole("button", { name: "Register the client" }));
    expect(await screen.findByText("s3cr3t")).toBeInTheDocument();
    await ui.click(screen.getByRole("link", { name: "Patients" }));
    const ask = screen.getByRole("alertdialog", { name: "Leave this page?" });
    expect(ask).toHaveTextContent("shown only once");
    await ui.click(within(ask).getByRole("button", { name: "Stay" }));
    expect(screen.getByText("s3cr3t")).toBeInTheDocument();
    await ui.click(screen.getByRole("button", { name: "Done, I copied it" }));
    await ui.click(screen.getByRole("link", { name: "Patients" }));
    expect(await screen.findByRole("heading", { name: "Patients page" })).toBeInTheDocument();
  });
});
