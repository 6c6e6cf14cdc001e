import type { ReactNode } from "react";
import { Link } from "react-router";
import { ApiError, isApiErrorBody } from "@/api/errors";
import { AUTHENTICATOR_PATH } from "@/lib/paths";
import "./error-message.css";

interface ErrorMessageProps {
  /** An ApiError, a raw `{"error", "detail"}` body, or any thrown value. */
  error: unknown;
  /** Short summary shown above the detail. */
  title?: string;
  /** What to do about it, in words (shown under the detail). */
  hint?: ReactNode;
  /** Optional retry action; renders a "Try again" button. */
  onRetry?: () => void;
}

/** The API's 403 to an admin whose session was opened without an authenticator code. */
export const TOTP_REQUIRED = "totp_required";

/** What an admin refused with `totp_required` does: set up the authenticator, then sign in with a code. */
function TotpRequiredHint() {
  return (
    <p className="error-message__hint">
      Admin rights need a sign-in with a code from your authenticator app: until then GaitLab refuses an
      admin&apos;s session every page but the set-up, patients and trends included.{" "}
      <Link to={AUTHENTICATOR_PATH}>Set up your authenticator</Link>, then sign out and sign in again with its
      6-digit code. (Already set it up? Sign out and sign in again with the code.)
    </p>
  );
}

interface Described {
  code: string | null;
  detail: string;
}

function describe(error: unknown): Described {
  if (error instanceof ApiError) return { code: error.code, detail: error.detail };
  if (isApiErrorBody(error)) return { code: error.error, detail: error.detail };
  if (error instanceof TypeError) {
    return { code: null, detail: "Could not reach the GaitLab server. Check the network connection." };
  }
  if (error instanceof Error && error.message) return { code: null, detail: error.message };
  return { code: null, detail: "An unexpected error occurred." };
}

/**
 * Renders the API's error shape `{"error": code, "detail": text}` accessibly. It is a live region (role alert):
 * screen readers read it out again at every change of its text, so keep title and hint fixed while it is
 * shown, and put text that changes on its own (a countdown) outside it.
 */
export function ErrorMessage({ error, title = "Something went wrong", hint, onRetry }: ErrorMessageProps) {
  const { code, detail } = describe(error);
  const shownHint = hint ?? (code === TOTP_REQUIRED ? <TotpRequiredHint /> : null);
  return (
    <div className="error-message" role="alert">
      <p className="error-message__title">{title}</p>
      <p className="error-message__detail">{detail}</p>
      {typeof shownHint === "string" ? <p className="error-message__hint">{shownHint}</p> : shownHint}
      {code !== null && (
        <p className="error-message__code">
          Error code: <code>{code}</code>
        </p>
      )}
      {onRetry && (
        <button type="button" className="button button--secondary" onClick={onRetry}>
          Try again
        </button>
      )}
    </div>
  );
}
