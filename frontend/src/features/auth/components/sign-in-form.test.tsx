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

const NO_CODE = {
  error: "invalid_credentials",
  detail:
    "invalid e-mail or password (an account with two-step verification also needs its authenticator code)",
};
const WRONG_CODE = {
  error: "invalid_totp",
  detail: "the authenticator code is wrong or was already used: enter the current 6-digit code",
};

describe("SignInForm", () => {
  it("offers the authenticator code after a sign-in without one fails, then sends it", async () => {
    const bodies: Record<string, unknown>[] = [];
    mockFetch(async (request) => {
      const body = (await request.json()) as Record<string, unknown>;
      bodies.push(body);
      return body["totp"] ? jsonResponse(ME) : jsonResponse(NO_CODE, 401);
    });
    renderWithProviders(app(), { route: "/sign-in" });
    expect(screen.queryByLabelText("Authenticator code")).not.toBeInTheDocument();
    await fillCredentials();
    // The same answer as a wrong password: shown as a failure, with the code field offered (optional).
    expect(await screen.findByRole("alert")).toHaveTextContent("needs its authenticator code");
    const code = screen.getByLabelText("Authenticator code");
    expect(code).toHaveAttribute("autocomplete", "one-time-code");
    expect(code).not.toBeRequired();
    expect(bodies[0]).toEqual({ email: "a@b.c", password: "secret" });

    await userEvent.type(code, "123 456");
    await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
    expect(await screen.findByText("patient list")).toBeInTheDocument();
    expect(bodies[1]).toEqual({ email: "a@b.c", password: "secret", totp: "123456" });
  });

  it("says that the code was wrong and selects it for the next one", async () => {
    mockFetch(async (request) => {
      const body = (await request.json()) as Record<string, unknown>;
      return body["totp"] ? jsonResponse(WRONG_CODE, 401) : jsonResponse(NO_CODE, 401);
    });
    renderWithProviders(app(), { route: "/sign-in" });
    await fillCredentials();
    const code = await screen.findByLabelText("Authenticator code");
    await userEvent.type(code, "000000");
    await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
    const alert = await screen.findByText("Wrong authenticator code");
    expect(alert.closest("[role=alert]")).toHaveTextContent("the authenticator code is wrong");
    expect(screen.queryByText("Sign-in failed")).not.toBeInTheDocument();
    await waitFor(() => expect(screen.getByLabelText("Authenticator code")).toHaveFocus());
    expect(screen.getByLabelText("Authenticator code")).toHaveAttribute("aria-invalid", "true");
  });

  it("sends no code when the field is left empty", async () => {
    const bodies: Record<string, unknown>[] = [];
    mockFetch(async (request) => {
      bodies.push((await request.json()) as Record<string, unknown>);
      return bodies.length === 1 ? jsonResponse(NO_CODE, 401) : jsonResponse(ME);
    });
    renderWithProviders(app(), { route: "/sign-in" });
    await fillCredentials();
    expect(await screen.findByRole("alert")).toHaveTextContent("invalid e-mail or password");
    await userEvent.click(screen.getByRole("button", { name: "Sign in" }));
    expect(await screen.findByText("patient list")).toBeInTheDocument();
    expect(bodies[1]).toEqual({ email: "a@b.c", password: "secret" });
  });
});
