import {
  Component,
  lazy,
  Suspense,
  useCallback,
  useEffect,
  useId,
  useRef,
  useState,
  type ReactNode,
  type SyntheticEvent,
} from "react";
import { useNavigate } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import {
  useConfirmTotp,
  useForgetTotpMutations,
  useMe,
  useSignOut,
  useStartTotpEnrolment,
  type TotpEnrolment,
} from "../api/auth";
import { CodeField } from "./code-field";
import { INVALID_TOTP } from "./sign-in-form";

// The QR encoder is only needed here: loaded with this step, not with the app.
const QrCode = lazy(() => import("./qr-code"));

/** The API's 403 when the password (or the current code, for an account that has an authenticator) is wrong. */
export const REAUTHENTICATION_FAILED = "reauthentication_failed";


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

interface Countdown {
  /** seconds left (0: not waiting) */
  leftS: number;
  /** the wait it started from (0: no wait since the last reset) */
  fromS: number;
  /** start a wait of that many seconds; 0 forgets the last one */
  start: (seconds: number) => void;
}

/** Counts a wait down to zero, one second at a time. */
function useCountdown(): Countdown {
  const [leftS, setLeftS] = useState(0);
  const [fromS, setFromS] = useState(0);
  useEffect(() => {
    if (leftS <= 0) return;
    const timer = setTimeout(() => setLeftS((s) => s - 1), 1000);
    return () => clearTimeout(timer);
  }, [leftS]);
  const start = useCallback((seconds: number) => {
    setFromS(seconds);
    setLeftS(seconds);
  }, []);
  return { leftS, fromS, start };
}

/**
 * The back-off's wait, kept out of the error's alert (whose text must not change: a live region is read out
 * again at every change): a visible countdown that is not read out (role timer), and a polite status that
 * speaks twice, when the wait starts and when it is over. The status is always rendered, so that screen
 * readers already watch it when its text appears.
 */
function WaitNotice({ countdown: { leftS, fromS } }: { countdown: Countdown }) {
  const waiting = leftS > 0;
  const said = waiting ? `Wait ${String(fromS)} s, then try again.` : fromS > 0 ? "You can try again now." : "";
  return (
    <>
      {waiting && (
        <p role="timer" aria-live="off" className="muted">
          You can try again in {leftS} s.
        </p>
      )}
      <p role="status" aria-live="polite" className={waiting || !said ? "visually-hidden" : "muted"}>
        {said}
      </p>
    </>
  );
}

/** Keeps the page (and the key to type) when the QR code cannot be drawn, typically when its lazily loaded
 * chunk is gone after a deploy (a tab opened before it): without it the root error page replaces everything. */
class QrCodeBoundary extends Component<{ children: ReactNode }, { failed: boolean }> {
  override state = { failed: false };

  static getDerivedStateFromError(): { failed: boolean } {
    return { failed: true };
  }

  override render() {
    if (this.state.failed) {
      return (
        <p className="muted">
          The QR code could not be drawn here. Use the key below: type it into the app by hand.
        </p>
      );
    }
    return this.props.children;
  }
}

interface Explained {
  title: string;
  hint: ReactNode;
}

/** What an error of the set-up means and what to do, in words. */
function explain(error: unknown, step: "start" | "confirm", withCode: boolean): Explained | null {
  if (!(error instanceof ApiError)) return null;
  if (error.status === 429) {
    // fixed text: the countdown is shown next to it (WaitNotice), not in this alert
    return {
      title: "Too many wrong attempts",
      hint: "For your account's safety GaitLab waits after wrong passwords or codes before it checks the next one. Each further wrong attempt makes the wait longer.",
    };
  }
  if (error.code === REAUTHENTICATION_FAILED) {
    return withCode
      ? {
          title: "Wrong password or authenticator code",
          hint: "Enter your GaitLab password and the code your current authenticator app shows now (a code works once).",
        }
      : {
          // the code field was hidden, yet the account may have an authenticator (set up since this session
          // was opened, here or elsewhere): the answer does not say which of the two was refused
          title: "Wrong password or missing code",
          hint: "Enter the password you sign in with. If your account already has an authenticator, enter its current code too (the field is now shown).",
        };
  }
  if (step === "confirm" && error.code === INVALID_TOTP) {
    return {
      title: "Wrong code",
      // Starting again in another tab replaces the pending key without a 409: this tab's key then fails here.
      hint: "The code does not match the key on this page. Enter the 6-digit code the app shows now for it. If the set-up was started again in another tab or window, only the newest key works: start again here and add the key then shown. If it keeps failing, check that the phone sets its clock automatically (each wrong code counts as a failed sign-in).",
    };
  }
  if (step === "confirm" && error.status === 409) {
    return {
      title: "This set-up is no longer open",
      // the only 409: no key is pending, i.e. a set-up was confirmed elsewhere (starting again elsewhere is a 422)
      hint: "No new key is waiting to be confirmed: the set-up was probably finished in another tab or window, and the authenticator added there is now the one in use. To add another one, start again (with a current code of that authenticator).",
    };
  }
  if (error.status === 401) return { title: "You are signed out", hint: "Your session has ended: sign in again." };
  return null;
}

/**
 * Set up or replace the signed-in user's authenticator app (TOTP): the password (and, when the account has an
 * authenticator, its current code), then the new key as a QR code and as text to type, then a code of it to
 * confirm. An admin's session opened without a code is refused every API route but the sign-in's own (patients
 * and trends too): the last step says so and offers the new sign-in. The password, the codes and the new key
 * leave the mutation cache as soon as they are no longer needed (see useForgetTotpMutations).
 */
export function AuthenticatorSetup() {
  const id = useId();
  const me = useMe();
  const start = useStartTotpEnrolment();
  const confirm = useConfirmTotp();
  const forgetTotpMutations = useForgetTotpMutations();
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
  const countdown = useCountdown();
  const waitS = countdown.leftS;
  const stepHeading = useRef<HTMLHeadingElement>(null);

  const sessionHasCode = me.data?.mfa === true;
  const withCode = sessionHasCode || askCurrentCode;
  const isAdmin = me.data?.role === "admin";

  useEffect(() => {
    if (enrolment || done) stepHeading.current?.focus();
  }, [enrolment, done]);

  function onError(error: Error) {
    const wait = retryAfterSeconds(error);
    if (wait !== null) countdown.start(wait);
    // a refused password, or a set-up finished elsewhere (409): the account may have an authenticator now
    if (error instanceof ApiError && (error.code === REAUTHENTICATION_FAILED || error.status === 409)) {
      setAskCurrentCode(true);
    }
  }

  /** Drops both mutations (the password and codes they were sent with, the new key) from the hooks and the
   * cache; the key on screen lives in `enrolment` only. */
  function forgetMutations() {
    start.reset();
    confirm.reset();
    forgetTotpMutations();
  }

  function submitStart(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const code = digits(currentCode);
    setStartedWithCode(withCode);
    countdown.start(0);
    start.mutate(
      { password, ...(withCode && code ? { code } : {}) },
      {
        onSuccess: (result) => {
          setEnrolment(result);
          setPassword("");
          setCurrentCode("");
          setNewCode("");
          forgetMutations();
        },
        onError,
      },
    );
  }

  function submitConfirm(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    countdown.start(0);
    confirm.mutate(digits(newCode), {
      onSuccess: () => {
        setDone(true);
        setEnrolment(null);
        forgetMutations();
      },
      onError,
    });
  }

  function restart() {
    setEnrolment(null);
    forgetMutations();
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
              alone: GaitLab refuses it every page but this one, patients and trends included. Sign out, then sign in
              with your password and the 6-digit code the app shows.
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
    const confirmError = confirm.isError ? explain(confirm.error, "confirm", startedWithCode) : null;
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
        <QrCodeBoundary key={enrolment.provisioning_uri}>
          <Suspense fallback={<Spinner label="Drawing the QR code…" />}>
            <QrCode text={enrolment.provisioning_uri} label="QR code to add GaitLab to an authenticator app" />
          </Suspense>
        </QrCodeBoundary>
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
          <CodeField
            id={`${id}-new-code`}
            label="Code from the app"
            hint="The 6-digit code the app now shows for GaitLab. Until you confirm, nothing changes."
            required
            invalid={wrongCode}
            value={newCode}
            onChange={setNewCode}
          />
          {confirm.isError && (
            <ErrorMessage
              error={confirm.error}
              title={confirmError?.title ?? "Could not confirm the authenticator"}
              hint={confirmError?.hint}
            />
          )}
          <WaitNotice countdown={countdown} />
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

  const startError = start.isError ? explain(start.error, "start", startedWithCode) : null;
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
          every sign-in, after the password. Admins must sign in with it: an admin&apos;s session opened without a
          code can open no page but this one, patients and trends included.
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
        <CodeField
          id={`${id}-current-code`}
          label="Current authenticator code"
          hint={
            sessionHasCode
              ? "The 6-digit code your current authenticator app shows now."
              : "If your account already has an authenticator, the 6-digit code it shows now; otherwise leave this empty."
          }
          required={sessionHasCode}
          value={currentCode}
          onChange={setCurrentCode}
        />
      )}
      {start.isError && (
        <ErrorMessage
          error={start.error}
          title={startError?.title ?? "Could not start the set-up"}
          hint={startError?.hint}
        />
      )}
      <WaitNotice countdown={countdown} />
      <button type="submit" className="button button--primary" disabled={start.isPending || waitS > 0}>
        {start.isPending ? "Checking…" : "Continue"}
      </button>
    </form>
  );
}
