import { useEffect, useId, useRef, useState, type SyntheticEvent } from "react";
import { useNavigate, useSearchParams } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { useSignIn } from "../api/auth";
import { safeNext } from "./require-auth";

/** The back end's answer (401) when the account has TOTP and the sign-in carried no code. */
export const TOTP_REQUIRED = "totp_required";

function needsTotp(error: unknown): error is ApiError {
  return error instanceof ApiError && error.code === TOTP_REQUIRED;
}

export function SignInForm() {
  const id = useId();
  const [email, setEmail] = useState("");
  const [password, setPassword] = useState("");
  const [totp, setTotp] = useState("");
  const [askTotp, setAskTotp] = useState(false);
  const totpRef = useRef<HTMLInputElement>(null);
  const signIn = useSignIn();
  const navigate = useNavigate();
  const [params] = useSearchParams();

  // Move focus to the code field when it appears (the user was pressing "Sign in", not choosing a field).
  useEffect(() => {
    if (askTotp) totpRef.current?.focus();
  }, [askTotp]);

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const code = totp.replace(/\s/g, "");
    signIn.mutate(
      { email, password, ...(askTotp && code ? { totp: code } : {}) },
      {
        onSuccess: () => void navigate(safeNext(params.get("next")), { replace: true }),
        onError: (error) => {
          if (needsTotp(error)) setAskTotp(true);
        },
      },
    );
  }

  // "Code required" is a prompt, not a failure: it only reveals the code field (with its hint).
  const showError = signIn.isError && !needsTotp(signIn.error);
  return (
    <form className="card form" onSubmit={submit} aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Sign in to your clinic</h2>
      <div className="field">
        <label htmlFor={`${id}-email`}>E-mail</label>
        <input
          id={`${id}-email`}
          type="email"
          autoComplete="username"
          required
          value={email}
          onChange={(e) => setEmail(e.target.value)}
        />
      </div>
      <div className="field">
        <label htmlFor={`${id}-password`}>Password</label>
        <input
          id={`${id}-password`}
          type="password"
          autoComplete="current-password"
          required
          value={password}
          onChange={(e) => setPassword(e.target.value)}
        />
      </div>
      {askTotp && (
        <div className="field">
          <label htmlFor={`${id}-totp`}>Authenticator code</label>
          <p id={`${id}-totp-hint`} className="muted" role="status">
            This account is protected by two-step verification: enter the 6-digit code of your authenticator
            app.
          </p>
          <input
            id={`${id}-totp`}
            type="text"
            inputMode="numeric"
            autoComplete="one-time-code"
            pattern="\s*(\d\s*){6}"
            maxLength={10}
            required
            ref={totpRef}
            aria-describedby={`${id}-totp-hint`}
            value={totp}
            onChange={(e) => setTotp(e.target.value)}
          />
        </div>
      )}
      {showError && <ErrorMessage error={signIn.error} title="Sign-in failed" />}
      <button type="submit" className="button button--primary" disabled={signIn.isPending}>
        {signIn.isPending ? "Signing in…" : "Sign in"}
      </button>
    </form>
  );
}
