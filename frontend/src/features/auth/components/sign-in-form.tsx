import { useEffect, useId, useRef, useState, type SyntheticEvent } from "react";
import { useNavigate, useSearchParams } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { useSignIn } from "../api/auth";
import { CodeField } from "./code-field";
import { safeNext } from "./require-auth";

/** The back end's answer (401) to a wrong e-mail or password — and, so that it tells nothing about the
 * password, to the right password of an account that needs an authenticator code when none was sent. */
export const INVALID_CREDENTIALS = "invalid_credentials";
/** The back end's answer (401) when the code sent is wrong or used (judged before the password). */
export const INVALID_TOTP = "invalid_totp";

function failedWith(error: unknown, code: string): error is ApiError {
  return error instanceof ApiError && error.code === code;
}

export function SignInForm() {
  const id = useId();
  const [email, setEmail] = useState("");
  const [password, setPassword] = useState("");
  const [totp, setTotp] = useState("");
  // The code field appears after a failed sign-in without a code (the answer cannot say whether one was
  // needed) and stays; it is optional, since accounts without two-step verification leave it empty.
  // `?totp=1` (from the authenticator set-up, which just gave the account one) shows it at once.
  const [params] = useSearchParams();
  const [askTotp, setAskTotp] = useState(() => params.get("totp") === "1");
  const [focusTotp, setFocusTotp] = useState(0);
  const totpRef = useRef<HTMLInputElement>(null);
  const signIn = useSignIn();
  const navigate = useNavigate();

  // After a wrong code, the code field gets the focus with its text selected, ready for the next code.
  useEffect(() => {
    if (!focusTotp) return;
    totpRef.current?.focus();
    totpRef.current?.select();
  }, [focusTotp]);

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const code = totp.replace(/\s/g, "");
    signIn.mutate(
      { email, password, ...(askTotp && code ? { totp: code } : {}) },
      {
        onSuccess: () => void navigate(safeNext(params.get("next")), { replace: true }),
        onError: (error) => {
          if (failedWith(error, INVALID_CREDENTIALS)) setAskTotp(true);
          if (failedWith(error, INVALID_TOTP)) {
            setAskTotp(true);
            setFocusTotp((n) => n + 1);
          }
        },
      },
    );
  }

  const wrongCode = signIn.isError && failedWith(signIn.error, INVALID_TOTP);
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
        <CodeField
          id={`${id}-totp`}
          label="Authenticator code"
          hint="If your account uses two-step verification, enter the 6-digit code of your authenticator app; otherwise leave this empty."
          inputRef={totpRef}
          invalid={wrongCode}
          value={totp}
          onChange={setTotp}
        />
      )}
      {signIn.isError && (
        <ErrorMessage
          error={signIn.error}
          title={wrongCode ? "Wrong authenticator code" : "Sign-in failed"}
        />
      )}
      <button type="submit" className="button button--primary" disabled={signIn.isPending}>
        {signIn.isPending ? "Signing in…" : "Sign in"}
      </button>
    </form>
  );
}
