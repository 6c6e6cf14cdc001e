import { act, screen, waitFor, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import type { QueryClient } from "@tanstack/react-query";
import { Link, Route, Routes } from "react-router";
import { afterEach, describe, expect, it, vi } from "vitest";
import { ApiError } from "@/api/errors";
import { ME_QUERY_KEY } from "@/lib/query-client";
import { AUTHENTICATOR_PATH } from "@/lib/paths";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { AccountMenu } from "./account-menu";
import { AuthenticatorSetup, groupSecret, retryAfterSeconds } from "./authenticator-setup";
import { SignInForm } from "./sign-in-form";

const SECRET = "JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP";
const ENROLMENT = {
  provisioning_uri: `otpauth://totp/GaitLab:new-admin%40clinic.test?secret=${SECRET}&issuer=GaitLab`,
  secret: SECRET,
};

function me(mfa: boolean, role = "admin") {
  return { id: "u", clinic_id: "c", email: "new-admin@clinic.test", display_name: "New Admin", role, mfa };
}

interface Call {
  path: string;
  body: unknown;
}

/** A fake back end: /me, then the enrolment answers given (in order) per path; records every POST. */
function backEnd(session: ReturnType<typeof me>, answers: Record<string, Response[]>) {
  const calls: Call[] = [];
  mockFetch(async (request) => {
    const path = new URL(request.url).pathname;
    if (path === "/api/v1/auth/me") return jsonResponse(session);
    const text = await request.text();
    calls.push({ path, body: text ? (JSON.parse(text) as unknown) : null });
    if (path === "/api/v1/auth/logout") return new Response(null, { status: 204 });
    const next = answers[path]?.shift();
    if (!next) throw new Error(`unexpected ${path}`);
    return next;
  });
  return calls;
}

function app() {
  return (
    <>
      <Routes>
        <Route path={AUTHENTICATOR_PATH} element={<AuthenticatorSetup />} />
        <Route path="/sign-in" element={<SignInForm />} />
        <Route path="/patients" element={<p>Patients</p>} />
      </Routes>
      <Link to="/patients">Leave the page</Link>
    </>
  );
}

/** Everything the mutation cache holds (variables, data, errors of every mutation), as text to search. */
function mutationCache(queryClient: QueryClient): string {
  return JSON.stringify(
    queryClient
      .getMutationCache()
      .getAll()
      .map((m) => m.state),
  );
}

const REFUSED = {
  error: "reauthentication_failed",
  detail: "starting a TOTP enrolment needs the password: one of them is missing or wrong",
};
const WRONG_CODE = { error: "invalid_totp", detail: "the code does not match; check the authenticator app's clock" };

const noContent = () => new Response(null, { status: 204 });

describe("AuthenticatorSetup", () => {
  it("sets up an admin's first authenticator: password, QR code and typed key, code; then the new sign-in", async () => {
    const calls = backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [noContent()],
    });
    renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await screen.findByRole("heading", { name: "Set up an authenticator app" });
    // an admin's password-only session is refused every API route but /auth/… (auth/dependencies.py)
    expect(screen.getByText(/can open no page but this one, patients and trends included/)).toBeInTheDocument();
    // no authenticator yet (the session was opened without a code): the password alone
    expect(screen.queryByLabelText("Current authenticator code")).not.toBeInTheDocument();
    await userEvent.type(screen.getByLabelText("Password"), "correct horse");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));

    const heading = await screen.findByRole("heading", { name: "Add GaitLab to your authenticator app" });
    await waitFor(() => expect(heading).toHaveFocus());
    expect(calls).toEqual([{ path: "/api/v1/auth/totp", body: { password: "correct horse" } }]);
    const qr = await screen.findByRole("img", { name: /QR code/ });
    expect(qr.querySelector("path")?.getAttribute("d")).toMatch(/^M\d+ \d+h1v1h-1z/);
    // the same key to type by hand, in groups of four
    expect(screen.getByText("JBSW Y3DP EHPK 3PXP JBSW Y3DP EHPK 3PXP")).toBeInTheDocument();
    expect(screen.getByRole("link", { name: "Open the key in the app" })).toHaveAttribute(
      "href",
      ENROLMENT.provisioning_uri,
    );

    await userEvent.type(screen.getByLabelText("Code from the app"), "123 456");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    const status = await screen.findByRole("status");
    expect(status).toHaveTextContent("Admin rights need a new sign-in with a code.");
    expect(status).toHaveTextContent("refuses it every page but this one, patients and trends included");
    expect(calls[1]).toEqual({ path: "/api/v1/auth/totp/confirm", body: { code: "123456" } });

    await userEvent.click(screen.getByRole("button", { name: "Sign out and sign in with the code" }));
    // the sign-in form asks for the code at once
    expect(await screen.findByLabelText("Authenticator code")).toBeInTheDocument();
    expect(calls[2]?.path).toBe("/api/v1/auth/logout");
  });

  it("replaces the authenticator of a session opened with a code: the current code is required and sent", async () => {
    const calls = backEnd(me(true), {
      "/api/v1/auth/totp": [jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [noContent()],
    });
    renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await screen.findByRole("heading", { name: "Replace your authenticator app" });
    expect(screen.getByLabelText("Current authenticator code")).toBeRequired();
    await userEvent.type(screen.getByLabelText("Password"), "pw");
    await userEvent.type(screen.getByLabelText("Current authenticator code"), "654321");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await userEvent.type(await screen.findByLabelText("Code from the app"), "111222");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    const status = await screen.findByRole("status");
    expect(status).toHaveTextContent("previous authenticator no longer signs you in");
    expect(status).not.toHaveTextContent("Admin rights need a new sign-in");
    expect(screen.queryByRole("button", { name: /Sign out/ })).not.toBeInTheDocument();
    expect(calls[0]).toEqual({ path: "/api/v1/auth/totp", body: { password: "pw", code: "654321" } });
  });

  it("says a refused password in words and then offers the current code (an account that has one)", async () => {
    const calls = backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(REFUSED, 403), jsonResponse(ENROLMENT)],
    });
    renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), "wrong");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    const alert = await screen.findByRole("alert");
    // the code field was hidden, yet the account may have an authenticator set up since: the 403 may be about it
    expect(within(alert).getByText("Wrong password or missing code")).toBeInTheDocument();
    expect(alert).toHaveTextContent("Enter the password you sign in with");
    const code = screen.getByLabelText("Current authenticator code");
    expect(code).not.toBeRequired();
    await userEvent.type(code, "000111");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await screen.findByLabelText("Code from the app");
    expect(calls[1]).toEqual({ path: "/api/v1/auth/totp", body: { password: "wrong", code: "000111" } });
  });

  it("names a wrong confirmation code and keeps the key on screen for another try", async () => {
    backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [jsonResponse(WRONG_CODE, 422), noContent()],
    });
    renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), "pw");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await userEvent.type(await screen.findByLabelText("Code from the app"), "999999");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    const alert = await screen.findByRole("alert");
    expect(within(alert).getByText("Wrong code")).toBeInTheDocument();
    expect(alert).toHaveTextContent("does not match the key on this page");
    // starting again in another tab replaces the pending key without a 409: this 422 is what that looks like
    expect(alert).toHaveTextContent(
      "If the set-up was started again in another tab or window, only the newest key works: start again here",
    );
    expect(screen.getByLabelText("Code from the app")).toHaveAttribute("aria-invalid", "true");
    expect(screen.getByText("JBSW Y3DP EHPK 3PXP JBSW Y3DP EHPK 3PXP")).toBeInTheDocument();
    await userEvent.clear(screen.getByLabelText("Code from the app"));
    await userEvent.type(screen.getByLabelText("Code from the app"), "123456");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    expect(await screen.findByRole("heading", { name: "Your authenticator app is set up" })).toBeInTheDocument();
  });

  describe("the back-off (429)", () => {
    afterEach(() => {
      vi.useRealTimers();
    });

    /** Let `seconds` pass, one second (one countdown step, each scheduled after the last render) at a time. */
    async function pass(seconds: number) {
      for (let i = 0; i < seconds; i++) await act(() => vi.advanceTimersByTimeAsync(1000));
    }

    it("keeps the alert's text fixed while the wait counts down outside it; a polite status speaks only at its start and end", async () => {
      vi.useFakeTimers({ shouldAdvanceTime: true });
      const user = userEvent.setup({ advanceTimers: vi.advanceTimersByTime.bind(vi) });
      const busy = { error: "too_many_requests", detail: "too many failed sign-ins from this address; retry in 8 s" };
      backEnd(me(false), { "/api/v1/auth/totp": [jsonResponse(busy, 429)] });
      renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
      await user.type(await screen.findByLabelText("Password"), "pw");
      // the status region is on the page before anything is said in it (screen readers watch it from then on)
      const status = screen.getByRole("status");
      expect(status).toHaveAttribute("aria-live", "polite");
      expect(status).toHaveTextContent(/^$/);
      const said: string[] = [];
      new MutationObserver(() => {
        const text = status.textContent;
        if (text && text !== said.at(-1)) said.push(text);
      }).observe(status, { subtree: true, childList: true, characterData: true });

      await user.click(screen.getByRole("button", { name: "Continue" }));
      const alert = await screen.findByRole("alert");
      expect(alert).toHaveTextContent("Too many wrong attempts");
      expect(alert).toHaveTextContent("Each further wrong attempt makes the wait longer.");
      const alertText = alert.textContent;
      const timer = screen.getByRole("timer");
      expect(timer).toHaveTextContent(/^You can try again in [78] s\.$/);
      expect(alert).not.toContainElement(timer);
      expect(status).not.toContainElement(timer);
      expect(screen.getByRole("button", { name: "Continue" })).toBeDisabled();

      await pass(3);
      expect(screen.getByRole("timer")).toHaveTextContent(/^You can try again in [45] s\.$/);
      expect(alert.textContent).toBe(alertText);
      expect(screen.getByRole("button", { name: "Continue" })).toBeDisabled();

      await pass(6);
      expect(screen.queryByRole("timer")).not.toBeInTheDocument();
      expect(status).toHaveTextContent("You can try again now.");
      expect(screen.getByRole("button", { name: "Continue" })).toBeEnabled();
      expect(screen.getByRole("alert").textContent).toBe(alertText);
      // read out twice in all: the wait as it starts, and its end
      expect(said).toEqual(["Wait 8 s, then try again.", "You can try again now."]);
    });
  });

  it("after a 409 (set-up finished elsewhere) says so, and offers the current code when starting again", async () => {
    const closed = { error: "conflict", detail: "no TOTP enrolment in progress: POST /api/v1/auth/totp first" };
    backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [jsonResponse(closed, 409)],
    });
    renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), "pw");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await userEvent.type(await screen.findByLabelText("Code from the app"), "123456");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    const alert = await screen.findByRole("alert");
    expect(within(alert).getByText("This set-up is no longer open")).toBeInTheDocument();
    expect(alert).toHaveTextContent("finished in another tab or window");
    await userEvent.click(screen.getByRole("button", { name: "Start again" }));
    // the account has an authenticator now: starting again needs its code
    expect(await screen.findByLabelText("Current authenticator code")).not.toBeRequired();
  });

  it("keeps no password, code or key in the mutation cache once they are no longer needed", async () => {
    const password = "first password 7f3a";
    backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(REFUSED, 403), jsonResponse(ENROLMENT), jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [jsonResponse(WRONG_CODE, 422), jsonResponse(WRONG_CODE, 422), noContent()],
    });
    const { queryClient } = renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), password);
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await screen.findByRole("alert");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await screen.findByLabelText("Code from the app");
    // the key is on screen (component state), but neither it nor the password is in the cache any more
    expect(screen.getByText(groupSecret(SECRET))).toBeInTheDocument();
    await waitFor(() => expect(mutationCache(queryClient)).not.toContain(password));
    expect(mutationCache(queryClient)).not.toContain(SECRET);

    await userEvent.type(screen.getByLabelText("Code from the app"), "999111");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    await screen.findByRole("alert");
    // "Start again" drops the wrong code's mutation at once
    await userEvent.click(screen.getByRole("button", { name: "Start again" }));
    expect(queryClient.getMutationCache().getAll()).toEqual([]);

    await userEvent.type(await screen.findByLabelText("Password"), password);
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await userEvent.type(await screen.findByLabelText("Code from the app"), "999222");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    await screen.findByRole("alert");
    expect(mutationCache(queryClient)).toContain("999222"); // shown: the error is about it
    await userEvent.clear(screen.getByLabelText("Code from the app"));
    await userEvent.type(screen.getByLabelText("Code from the app"), "123456");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    await screen.findByRole("heading", { name: "Your authenticator app is set up" });
    // done: the key is neither on screen nor in the cache
    expect(screen.queryByText(groupSecret(SECRET))).not.toBeInTheDocument();
    expect(queryClient.getMutationCache().getAll()).toEqual([]);
  });

  it("keeps no password, code or key in the mutation cache after the page is left mid-way", async () => {
    backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(REFUSED, 403), jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [jsonResponse(WRONG_CODE, 422)],
    });
    const { queryClient } = renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), "pw 1");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await screen.findByRole("alert");
    expect(mutationCache(queryClient)).toContain("pw 1"); // the refusal on screen is about it
    await userEvent.click(screen.getByRole("link", { name: "Leave the page" }));
    await screen.findByText("Patients");
    await waitFor(() => expect(queryClient.getMutationCache().getAll()).toEqual([]));
  });

  it("keeps no key or code in the mutation cache after leaving the page at the confirmation", async () => {
    backEnd(me(false), {
      "/api/v1/auth/totp": [jsonResponse(ENROLMENT)],
      "/api/v1/auth/totp/confirm": [jsonResponse(WRONG_CODE, 422)],
    });
    const { queryClient } = renderWithProviders(app(), { route: AUTHENTICATOR_PATH });
    await userEvent.type(await screen.findByLabelText("Password"), "pw 2");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));
    await userEvent.type(await screen.findByLabelText("Code from the app"), "999333");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    await screen.findByRole("alert");
    await userEvent.click(screen.getByRole("link", { name: "Leave the page" }));
    await screen.findByText("Patients");
    await waitFor(() => expect(queryClient.getMutationCache().getAll()).toEqual([]));
  });

  it("is linked from the account menu", async () => {
    mockFetch(() => Promise.resolve(jsonResponse(me(false))));
    const { queryClient } = renderWithProviders(<AccountMenu />);
    queryClient.setQueryData(ME_QUERY_KEY, me(false));
    expect(await screen.findByRole("link", { name: "Authenticator app" })).toHaveAttribute("href", AUTHENTICATOR_PATH);
  });
});

describe("authenticator set-up helpers", () => {
  it("groups the key in fours", () => {
    expect(groupSecret("JBSWY3DPEHPK3PXP")).toBe("JBSW Y3DP EHPK 3PXP");
    expect(groupSecret("ABCDEF")).toBe("ABCD EF");
  });

  it("reads the back-off's wait only from a 429", () => {
    expect(retryAfterSeconds(new ApiError(429, "too_many_requests", "… retry in 16 s"))).toBe(16);
    expect(retryAfterSeconds(new ApiError(403, "reauthentication_failed", "retry in 16 s"))).toBeNull();
  });
});
