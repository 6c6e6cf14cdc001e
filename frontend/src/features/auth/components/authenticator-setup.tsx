import { lazy, Suspense, useEffect, useId, useRef, useState, type ReactNode, type SyntheticEvent } from "react";
import { useNavigate } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { useConfirmTotp, useMe, useSignOut, useStartTotpEnrolment, type TotpEnrolment } from "../api/auth";
import { INVALID_TOTP } from "./sign-in-form";

// The QR encoder is only needed here: loaded with this step, not with the app.
const QrCode = lazy(() => import("./qr-code"));

/** The API's 403 when the password (or the current code, for an account that has an authenticator) is wrong. */
export const REAUTHENTICATION_FAILED = "reauthentication_failed";

const CODE_PATTERN = "\\s*(\\d\\s*){6}";

/** The base32 secret in groups of four characters, as it is easiest to type into an authenticator app. */
export function groupSecret(secret: string): string {
  return (secret.replace(/\s/g, "").match(/.{1,4}/g) ?? []).join(" ");
}

/** The wait (s) a 429 of the sign-in back-off asks for ("… retry in 8 s"); null for any other error. */
export function retryAfterSeconds(error: unknown): number | null {
  if (!(error instanceof ApiError) || error.status !== 429) return null;
  const match = /retry in (\d+)\s*s/.exec(error.detail);
  return match ? Number(match[1]) : 30;
}

function digits(code: string): string {
  return code.replace(/\s/g, "");
}

/** Counts a wait down to zero, one second at a time. */
function useCountdown(): [number, (seconds: number) => void] {
  const [left, setLeft] = useState(0);
  useEffect(() => {
    if (left <= 0) return;
    const timer = setTimeout(() => setLeft((s) => s - 1), 1000);
    return () => clearTimeout(timer);
  }, [left]);
  return [left, setLeft];
}

interface Explained {
  title: string;
  hint: ReactNode;
}

/** What an error of the set-up means and what to do, in words. */
function explain(error: unknown, step: "start" | "confirm", withCode: boolean, waitS: number): Explained | null {
  if (!(error instanceof ApiError)) return null;
  if (error.status === 429) {
    return {
      title: "Too many wrong attempts",
      hint:
        waitS > 0
          ? `For your account's safety GaitLab waits after wrong passwords or codes: try again in ${String(waitS)} s.`
          : "You can try again now. Each further wrong attempt makes the wait longer.",
    };
  }
  if (error.code === REAUTHENTICATION_FAILED) {
    return withCode
      ? {
          title: "Wrong password or authenticator code",
          hint: "Enter your GaitLab password and the code your current authenticator app shows now (a code works once).",
        }
      : {
          title: "Wrong password",
          hint: "Enter the password you sign in with. If your account already has an authenticator, enter its current code too (the field is now shown).",
        };
  }
  if (step === "confirm" && error.code === INVALID_TOTP) {
    return {
      title: "Wrong code",
      hint: "The code does not match the new key. Enter the 6-digit code the app shows now for GaitLab; if it keeps failing, check that the phone sets its clock automatically.",
    };
  }
  if (step === "confirm" && error.status === 409) {
    return {
      title: "This set-up is no longer open",
      hint: "It was finished or started again elsewhere (another tab or window). Start again.",
    };
  }
  if (error.status === 401) return { title: "You are signed out", hint: "Your session has ended: sign in again." };
  return null;
}

/**
 * Set up or replace the signed-in user's authenticator app (TOTP): the password (and, when the account has an
 * authenticator, its current code), then the new key as a QR code and as text to type, then a code of it to
 * confirm. An admin's session opened without a code never gets admin rights: the last step says so and offers
 * the new sign-in.
 */
export function AuthenticatorSetup() {
  const id = useId();
  const me = useMe();
  const start = useStartTotpEnrolment();
  const confirm = useConfirmTotp();
  const signOut = useSignOut();
  const navigate = useNavigate();
  const [password, setPassword] = useState("");
  const [currentCode, setCurrentCode] = useState("");
  const [newCode, setNewCode] = useState("");
  // A session opened with a code belongs to an account with an authenticator. One opened without may still
  // have one now (set up in this session): a refused password then also offers the code field.
  const [askCurrentCode, setAskCurrentCode] = useState(false);
  // whether the last start was sent with the code field on screen (what a refusal is about)
  const [startedWithCode, setStartedWithCode] = useState(false);
  const [enrolment, setEnrolment] = useState<TotpEnrolment | null>(null);
  const [done, setDone] = useState(false);
  const [waitS, setWaitS] = useCountdown();
  const stepHeading = useRef<HTMLHeadingElement>(null);

  const sessionHasCode = me.data?.mfa === true;
  const withCode = sessionHasCode || askCurrentCode;
  const isAdmin = me.data?.role === "admin";

  useEffect(() => {
    if (enrolment || done) stepHeading.current?.focus();
  }, [enrolment, done]);

  function onError(error: Error) {
    const wait = retryAfterSeconds(error);
    if (wait !== null) setWaitS(wait);
    if (error instanceof ApiError && error.code === REAUTHENTICATION_FAILED) setAskCurrentCode(true);
  }

  function submitStart(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const code = digits(currentCode);
    setStartedWithCode(withCode);
    start.mutate(
      { password, ...(withCode && code ? { code } : {}) },
      {
        onSuccess: (result) => {
          setEnrolment(result);
          setPassword("");
          setCurrentCode("");
          setNewCode("");
          confirm.reset();
        },
        onError,
      },
    );
  }

  function submitConfirm(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    confirm.mutate(digits(newCode), { onSuccess: () => setDone(true), onError });
  }

  function restart() {
    setEnrolment(null);
    start.reset();
    confirm.reset();
  }

  function signInAgain() {
    signOut.mutate(undefined, { onSettled: () => void navigate("/sign-in?totp=1") });
  }

  if (done) {
    return (
      <section className="card stack" aria-labelledby={`${id}-done`}>
        <h2 id={`${id}-done`} ref={stepHeading} tabIndex={-1}>
          Your authenticator app is set up
        </h2>
        <div role="status" className="stack">
          {sessionHasCode && <p>The previous authenticator no longer signs you in; use the new one from now on.</p>}
          {isAdmin && !sessionHasCode ? (
            <p>
              <strong>Admin rights need a new sign-in with a code.</strong> This session was opened with the password
              alone and never gets them. Sign out, then sign in with your password and the 6-digit code the app shows.
            </p>
          ) : (
            <p>From your next sign-in on, GaitLab asks for the 6-digit code from the app after your password.</p>
          )}
        </div>
        {!sessionHasCode && (
          <p>
            <button type="button" className="button button--primary" disabled={signOut.isPending} onClick={signInAgain}>
              Sign out and sign in with the code
            </button>
          </p>
        )}
      </section>
    );
  }

  if (enrolment) {
    const confirmError = confirm.isError ? explain(confirm.error, "confirm", startedWithCode, waitS) : null;
    const wrongCode = confirm.error instanceof ApiError && confirm.error.code === INVALID_TOTP;
    return (
      <section className="card stack" aria-labelledby={`${id}-scan`}>
        <h2 id={`${id}-scan`} ref={stepHeading} tabIndex={-1}>
          Add GaitLab to your authenticator app
        </h2>
        <p>
          In the app (for example Google Authenticator, Microsoft Authenticator, FreeOTP or your password manager),
          add an account and scan this QR code:
        </p>
        <Suspense fallback={<Spinner label="Drawing the QR code…" />}>
          <QrCode text={enrolment.provisioning_uri} label="QR code to add GaitLab to an authenticator app" />
        </Suspense>
        <p id={`${id}-secret-label`}>
          Or type this key by hand (time-based, 6 digits, every 30 s; the spaces do not matter):
        </p>
        <p>
          <code className="totp-secret" aria-describedby={`${id}-secret-label`}>
            {groupSecret(enrolment.secret)}
          </code>
        </p>
        <p className="muted">
          Using this device&apos;s own authenticator app? <a href={enrolment.provisioning_uri}>Open the key in the app</a>.
        </p>
        <form className="form" onSubmit={submitConfirm} aria-labelledby={`${id}-confirm`}>
          <h3 id={`${id}-confirm`}>Confirm with a code</h3>
          <div className="field">
            <label htmlFor={`${id}-new-code`}>Code from the app</label>
            <p id={`${id}-new-code-hint`} className="muted">
              The 6-digit code the app now shows for GaitLab. Until you confirm, nothing changes.
            </p>
            <input
              id={`${id}-new-code`}
              type="text"
              inputMode="numeric"
              autoComplete="one-time-code"
              pattern={CODE_PATTERN}
              maxLength={10}
              required
              aria-describedby={`${id}-new-code-hint`}
              aria-invalid={wrongCode || undefined}
              value={newCode}
              onChange={(e) => setNewCode(e.target.value)}
            />
          </div>
          {confirm.isError && (
            <ErrorMessage
              error={confirm.error}
              title={confirmError?.title ?? "Could not confirm the authenticator"}
              hint={confirmError?.hint}
            />
          )}
          <div className="toolbar">
            <button type="submit" className="button button--primary" disabled={confirm.isPending || waitS > 0}>
              {confirm.isPending ? "Checking…" : "Confirm"}
            </button>
            <button type="button" className="button button--secondary" onClick={restart}>
              Start again
            </button>
          </div>
        </form>
      </section>
    );
  }

  const startError = start.isError ? explain(start.error, "start", startedWithCode, waitS) : null;
  return (
    <form className="card form" onSubmit={submitStart} aria-labelledby={`${id}-start`}>
      <h2 id={`${id}-start`}>{sessionHasCode ? "Replace your authenticator app" : "Set up an authenticator app"}</h2>
      {sessionHasCode ? (
        <p>
          Your account signs in with a code from an authenticator app. To move to a new phone or app, confirm it is
          you with your password and a current code of the app you use now. That app keeps working until the new one
          is confirmed.
        </p>
      ) : (
        <p>
          An authenticator app on your phone shows a new 6-digit code every 30 seconds; GaitLab then asks for it at
          every sign-in, after the password. Admins need it for every admin page.
        </p>
      )}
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
      {withCode && (
        <div className="field">
          <label htmlFor={`${id}-current-code`}>Current authenticator code</label>
          <p id={`${id}-current-code-hint`} className="muted">
            {sessionHasCode
              ? "The 6-digit code your current authenticator app shows now."
              : "If your account already has an authenticator, the 6-digit code it shows now; otherwise leave this empty."}
          </p>
          <input
            id={`${id}-current-code`}
            type="text"
            inputMode="numeric"
            autoComplete="one-time-code"
            pattern={CODE_PATTERN}
            maxLength={10}
            required={sessionHasCode}
            aria-describedby={`${id}-current-code-hint`}
            value={currentCode}
            onChange={(e) => setCurrentCode(e.target.value)}
          />
        </div>
      )}
      {start.isError && (
        <ErrorMessage
          error={start.error}
          title={startError?.title ?? "Could not start the set-up"}
          hint={startError?.hint}
        />
      )}
      <button type="submit" className="button button--primary" disabled={start.isPending || waitS > 0}>
        {start.isPending ? "Checking…" : "Continue"}
      </button>
    </form>
  );
}
