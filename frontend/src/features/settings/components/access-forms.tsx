import { useEffect, useId, useRef, useState, type SyntheticEvent } from "react";
import { apiPath } from "@/api/paths";
import { ErrorMessage } from "@/components/error-message";
import { LeaveGuard } from "./leave-guard";
import {
  useCreateApiClient,
  useCreateUser,
  useForgetAccessSecrets,
  type CreatedApiClient,
  type NewUser,
} from "../api/access";

const MIN_PASSWORD = 12; // UserIn.password (users/endpoints.py)
const READ_SCOPE = "patient/*.read"; // the one scope an EHR client can have (auth/tokens.py)
type Role = NonNullable<NewUser["role"]>;

const ROLES: { value: Role; label: string }[] = [
  { value: "clinician", label: "Clinician" },
  { value: "viewer", label: "Viewer (reads only)" },
  { value: "admin", label: "Admin (users, settings)" },
];

/** Adds a user to the admin's clinic: e-mail, name, a first password (≥ 12 characters) and a role. The
 * password leaves the mutation cache once the answer is in (the error shown is kept in state). */
export function AddUserForm() {
  const id = useId();
  const create = useCreateUser();
  const forgetSecrets = useForgetAccessSecrets();
  const [error, setError] = useState<Error | null>(null);
  const [email, setEmail] = useState("");
  const [name, setName] = useState("");
  const [password, setPassword] = useState("");
  const [role, setRole] = useState<Role>("clinician");
  const [added, setAdded] = useState<{ email: string; role: Role } | null>(null);
  // what the last "Add the user" found missing, shown under each field (checked on submit, not by a disabled
  // button: that would say nothing, and would drop the keyboard focus to the page when it turns disabled)
  const [problems, setProblems] = useState<Partial<Record<"email" | "name" | "password", string>>>({});
  const emailField = useRef<HTMLInputElement>(null);
  const nameInput = useRef<HTMLInputElement>(null);
  const passwordField = useRef<HTMLInputElement>(null);
  const shortPassword = problems.password !== undefined;

  function check(): typeof problems {
    const found: typeof problems = {};
    if (!email.includes("@")) found.email = "Enter their e-mail address (it needs an @).";
    if (name.trim() === "") found.name = "Enter their name.";
    if (password.length < MIN_PASSWORD) found.password = "too short"; // the hint under the fields says the rule
    return found;
  }

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    if (create.isPending) return;
    const found = check();
    setProblems(found);
    const first = (["email", "name", "password"] as const).find((k) => found[k] !== undefined);
    if (first) {
      ({ email: emailField, name: nameInput, password: passwordField })[first].current?.focus();
      return;
    }
    const body = { email: email.trim(), display_name: name.trim(), password, role };
    setError(null);
    setAdded(null);
    create.mutate(body, {
      onSuccess: (user) => {
        setAdded({ email: user.email, role });
        setEmail("");
        setName("");
        setPassword("");
        setRole("clinician");
      },
      onError: setError,
      onSettled: () => {
        create.reset();
        forgetSecrets();
      },
    });
  }

  const describedBy = (field: "email" | "name") => (problems[field] ? `${id}-${field}-error` : undefined);
  const problem = (field: "email" | "name") =>
    problems[field] && (
      <span id={`${id}-${field}-error`} className="field-error">
        {problems[field]}
      </span>
    );

  return (
    <form className="form" onSubmit={submit} aria-label="Add a user" noValidate>
      <h3>Add a user</h3>
      <div className="form-grid">
        <div className="field">
          <label htmlFor={`${id}-email`}>E-mail</label>
          <input
            id={`${id}-email`}
            ref={emailField}
            type="email"
            autoComplete="off"
            value={email}
            aria-invalid={problems.email !== undefined}
            aria-describedby={describedBy("email")}
            onChange={(e) => setEmail(e.target.value)}
          />
          {problem("email")}
        </div>
        <div className="field">
          <label htmlFor={`${id}-name`}>Name</label>
          <input
            id={`${id}-name`}
            ref={nameInput}
            autoComplete="off"
            value={name}
            aria-invalid={problems.name !== undefined}
            aria-describedby={describedBy("name")}
            onChange={(e) => setName(e.target.value)}
          />
          {problem("name")}
        </div>
        <div className="field">
          <label htmlFor={`${id}-password`}>First password</label>
          <input
            id={`${id}-password`}
            ref={passwordField}
            type="password"
            autoComplete="new-password"
            value={password}
            aria-invalid={shortPassword}
            aria-describedby={`${id}-password-hint`}
            onChange={(e) => setPassword(e.target.value)}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-role`}>Role</label>
          <select id={`${id}-role`} value={role} onChange={(e) => setRole(e.target.value as Role)}>
            {ROLES.map((r) => (
              <option key={r.value} value={r.value}>
                {r.label}
              </option>
            ))}
          </select>
        </div>
      </div>
      <p id={`${id}-password-hint`} className={shortPassword ? "field-error" : "muted"}>
        First password: at least {MIN_PASSWORD} characters; give it to them in person.
      </p>
      <button type="submit" className="button button--primary" aria-disabled={create.isPending}>
        {create.isPending ? "Adding the user…" : "Add the user"}
      </button>
      {error && <ErrorMessage error={error} title="Could not add the user" />}
      {/* always in the page, so that screen readers announce the text when it appears */}
      <p role="status">
        {added &&
          !error &&
          `${added.email} can now sign in with that password${
            added.role === "admin" ? "; as an admin they first set up an authenticator app." : "."
          }`}
      </p>
    </form>
  );
}

/**
 * Registers an EHR client (OAuth 2 client credentials, read-only scope) and shows its id and secret once,
 * with the token request the integrator makes (docs/ehr.md). The secret lives in component state only (not
 * in the mutation cache) until "Done, I copied it".
 */
export function AddApiClientForm() {
  const id = useId();
  const create = useCreateApiClient();
  const forgetSecrets = useForgetAccessSecrets();
  const [error, setError] = useState<Error | null>(null);
  const [name, setName] = useState("");
  const [created, setCreated] = useState<CreatedApiClient | null>(null);
  const [noName, setNoName] = useState(false);
  const nameField = useRef<HTMLInputElement>(null);
  const credentialsHeading = useRef<HTMLHeadingElement>(null);

  // the credentials appear below the form: the focus goes to their heading (read from there, not announced)
  useEffect(() => {
    if (created) credentialsHeading.current?.focus();
  }, [created]);

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    if (create.isPending) return;
    setNoName(name.trim() === "");
    if (name.trim() === "") {
      nameField.current?.focus();
      return;
    }
    setError(null);
    create.mutate(
      { name: name.trim(), scopes: [READ_SCOPE] },
      {
        onSuccess: (client) => {
          setCreated(client);
          setName("");
        },
        onError: setError,
        onSettled: () => {
          create.reset();
          forgetSecrets();
        },
      },
    );
  }

  return (
    <form className="form" onSubmit={submit} aria-label="Register an EHR client" noValidate>
      <h3>Register an EHR client</h3>
      <p className="muted">
        The EHR reads patients, visits and their FHIR results ({READ_SCOPE}) with tokens it gets from these
        credentials; it cannot change anything.
      </p>
      <div className="field">
        <label htmlFor={`${id}-name`}>Name of the EHR or integration</label>
        <input
          id={`${id}-name`}
          autoComplete="off"
          ref={nameField}
          placeholder="Hospital EHR (Epic)"
          value={name}
          aria-invalid={noName}
          aria-describedby={noName ? `${id}-name-error` : undefined}
          onChange={(e) => setName(e.target.value)}
        />
        {noName && (
          <span id={`${id}-name-error`} className="field-error">
            Enter a name for the client (the EHR or integration it is for).
          </span>
        )}
      </div>
      <button type="submit" className="button button--primary" aria-disabled={create.isPending}>
        {create.isPending ? "Registering the client…" : "Register the client"}
      </button>
      {error && <ErrorMessage error={error} title="Could not register the client" />}
      <LeaveGuard
        when={create.isPending || created !== null}
        message={
          create.isPending
            ? "The client is being registered: its secret is shown only once, here. Leaving now registers the client without showing the secret (it would have to be revoked below)."
            : "The client's secret is shown only once: leave only once you have copied it. A lost secret means revoking the client below."
        }
      />
      {created && (
        <section className="notice" aria-labelledby={`${id}-credentials`}>
          <h4 id={`${id}-credentials`} ref={credentialsHeading} tabIndex={-1}>
            New EHR client credentials
          </h4>
          <p>
            <strong>Copy the secret now: it is shown only once.</strong> Give both to the EHR&apos;s integrator; revoke
            the client below if the secret is lost.
          </p>
          <dl className="credentials">
            <dt>Client</dt>
            <dd>{created.name}</dd>
            <dt>Client id</dt>
            <dd>
              <code>{created.client_id}</code>
            </dd>
            <dt>Client secret</dt>
            <dd>
              <code>{created.client_secret}</code>
            </dd>
            <dt>Token request</dt>
            <dd>
              <code>
                POST {window.location.origin + apiPath("/api/v1/oauth/token", {}, "post")} grant_type=client_credentials scope={created.scopes.join(" ")}
              </code>
            </dd>
          </dl>
          <button type="button" className="button" onClick={() => setCreated(null)}>
            Done, I copied it
          </button>
        </section>
      )}
    </form>
  );
}
