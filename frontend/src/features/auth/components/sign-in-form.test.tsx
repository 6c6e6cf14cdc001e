import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { Route, Routes } from "react-router";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { SignInForm } from "./sign-in-form";

const ME = { id: "u", clinic_id: "c", email: "a@b.c", display_name: "A", role: "admin" };

function app() {
  return (
    <Routes>
      <Route path="/sign-in" element={<SignInForm />} />
      <Route path="/patients" element={<p>patient list</p>} />
    </Routes>
  );
}

async function fillCredentials() {
  await userEvent.type(screen.getByLabelText("E-mail"), "a@b.c");
  await userEvent.type(screen.getByLabelText("Password"), "secret");
  await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
}

describe("SignInForm", () => {
  it("asks for the authenticator code when the API requires one, then sends it", async () => {
    const bodies: Record<string, unknown>[] = [];
    mockFetch(async (request) => {
      const body = (await request.json()) as Record<string, unknown>;
      bodies.push(body);
      if (!body["totp"]) {
        return jsonResponse(
          { error: "totp_required", detail: "this account needs the 6-digit code of its authenticator app" },
          401,
        );
      }
      return jsonResponse(ME);
    });
    renderWithProviders(app(), { route: "/sign-in" });
    expect(screen.queryByLabelText("Authenticator code")).not.toBeInTheDocument();
    await fillCredentials();
    const code = await screen.findByLabelText("Authenticator code");
    expect(code).toHaveFocus();
    expect(code).toHaveAttribute("autocomplete", "one-time-code");
    expect(screen.queryByRole("alert")).not.toBeInTheDocument(); // a prompt, not a failure
    expect(bodies[0]).toEqual({ email: "a@b.c", password: "secret" });

    await userEvent.type(code, "123 456");
    await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
    expect(await screen.findByText("patient list")).toBeInTheDocument();
    expect(bodies[1]).toEqual({ email: "a@b.c", password: "secret", totp: "123456" });
  });

  it("shows a wrong code as a sign-in failure and keeps the code field", async () => {
    mockFetch(async (request) => {
      const body = (await request.json()) as Record<string, unknown>;
      return body["totp"]
        ? jsonResponse({ error: "invalid_credentials", detail: "wrong e-mail, password or code" }, 401)
        : jsonResponse({ error: "totp_required", detail: "code needed" }, 401);
    });
    renderWithProviders(app(), { route: "/sign-in" });
    await fillCredentials();
    await userEvent.type(await screen.findByLabelText("Authenticator code"), "000000");
    await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
    expect(await screen.findByRole("alert")).toHaveTextContent("wrong e-mail, password or code");
    await waitFor(() => expect(screen.getByLabelText("Authenticator code")).toBeInTheDocument());
  });

  it("does not show the code field for accounts without TOTP", async () => {
    mockFetch(() =>
      Promise.resolve(jsonResponse({ error: "invalid_credentials", detail: "wrong e-mail or password" }, 401)),
    );
    renderWithProviders(app(), { route: "/sign-in" });
    await fillCredentials();
    expect(await screen.findByRole("alert")).toHaveTextContent("wrong e-mail or password");
    expect(screen.queryByLabelText("Authenticator code")).not.toBeInTheDocument();
  });
});
