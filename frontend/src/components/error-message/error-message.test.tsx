import { render, screen } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { MemoryRouter } from "react-router";
import { describe, expect, it, vi } from "vitest";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "./error-message";

describe("ErrorMessage", () => {
  it("renders the code and detail of a raw API error body", () => {
    render(<ErrorMessage error={{ error: "not_found", detail: "Recording 42 does not exist." }} />);
    const alert = screen.getByRole("alert");
    expect(alert).toHaveTextContent("Recording 42 does not exist.");
    expect(alert).toHaveTextContent("Error code: not_found");
  });

  it("renders an ApiError and a custom title", () => {
    render(<ErrorMessage error={new ApiError(409, "conflict", "Already uploaded.")} title="Upload failed" />);
    expect(screen.getByRole("alert")).toHaveTextContent(/Upload failed.*Already uploaded\..*conflict/);
  });

  it("explains network failures without an error code", () => {
    render(<ErrorMessage error={new TypeError("Failed to fetch")} />);
    const alert = screen.getByRole("alert");
    expect(alert).toHaveTextContent("Could not reach the GaitLab server");
    expect(alert).not.toHaveTextContent("Error code");
  });

  it("offers a retry button when given onRetry", async () => {
    const onRetry = vi.fn();
    render(<ErrorMessage error="boom" onRetry={onRetry} />);
    expect(screen.getByRole("alert")).toHaveTextContent("An unexpected error occurred.");
    await userEvent.click(screen.getByRole("button", { name: "Try again" }));
    expect(onRetry).toHaveBeenCalledTimes(1);
  });

  it("tells an admin refused with totp_required what to do, with a link to the authenticator set-up", () => {
    render(
      <MemoryRouter>
        <ErrorMessage error={new ApiError(403, "totp_required", "admin rights need a session opened with a TOTP code")} />
      </MemoryRouter>,
    );
    const alert = screen.getByRole("alert");
    expect(alert).toHaveTextContent("Admin rights need a sign-in with a code from your authenticator app");
    // not only admin pages: every page but the set-up refuses such a session (auth/dependencies.py)
    expect(alert).toHaveTextContent("every page but the set-up, patients and trends included");
    expect(screen.getByRole("link", { name: "Set up your authenticator" })).toHaveAttribute(
      "href",
      "/account/authenticator",
    );
  });

  it("shows a hint given by the caller", () => {
    render(<ErrorMessage error={new ApiError(422, "invalid_totp", "no match")} hint="Enter the code shown now." />);
    expect(screen.getByRole("alert")).toHaveTextContent(/no match.*Enter the code shown now\..*invalid_totp/);
  });
});
