import { screen } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { Route, Routes } from "react-router";
import { describe, expect, it, vi } from "vitest";
import { AUTHENTICATOR_PATH } from "@/lib/paths";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { AuthenticatorSetup } from "./authenticator-setup";

// A tab opened before a deploy asks for a QR chunk that is no longer on the server: the lazy import rejects.
vi.mock("./qr-code", () =>
  Promise.reject(new TypeError("Failed to fetch dynamically imported module: /assets/qr-code-old.js")),
);

const SECRET = "JBSWY3DPEHPK3PXPJBSWY3DPEHPK3PXP";

describe("AuthenticatorSetup without its QR code chunk", () => {
  it("keeps the page and the key to type, and says to use the key", async () => {
    vi.spyOn(console, "error").mockImplementation(() => undefined); // React reports the caught error
    const paths: string[] = [];
    mockFetch((request) => {
      const path = new URL(request.url).pathname;
      paths.push(path);
      if (path === "/api/v1/auth/me") {
        return Promise.resolve(
          jsonResponse({ id: "u", clinic_id: "c", email: "a@clinic.test", display_name: "A", role: "admin", mfa: false }),
        );
      }
      if (path === "/api/v1/auth/totp") {
        return Promise.resolve(jsonResponse({ provisioning_uri: `otpauth://totp/GaitLab:a?secret=${SECRET}`, secret: SECRET }));
      }
      if (path === "/api/v1/auth/totp/confirm") return Promise.resolve(new Response(null, { status: 204 }));
      throw new Error(`unexpected ${path}`);
    });
    renderWithProviders(
      <Routes>
        <Route path={AUTHENTICATOR_PATH} element={<AuthenticatorSetup />} />
      </Routes>,
      { route: AUTHENTICATOR_PATH },
    );
    await userEvent.type(await screen.findByLabelText("Password"), "pw");
    await userEvent.click(screen.getByRole("button", { name: "Continue" }));

    expect(await screen.findByText(/The QR code could not be drawn here\. Use the key below/)).toBeInTheDocument();
    expect(screen.queryByRole("img", { name: /QR code/ })).not.toBeInTheDocument();
    expect(screen.getByRole("heading", { name: "Add GaitLab to your authenticator app" })).toBeInTheDocument();
    expect(screen.getByText("JBSW Y3DP EHPK 3PXP JBSW Y3DP EHPK 3PXP")).toBeInTheDocument();
    // and the set-up can still be finished with that key
    await userEvent.type(screen.getByLabelText("Code from the app"), "123456");
    await userEvent.click(screen.getByRole("button", { name: "Confirm" }));
    expect(await screen.findByRole("heading", { name: "Your authenticator app is set up" })).toBeInTheDocument();
    expect(paths).toContain("/api/v1/auth/totp/confirm");
  });
});
