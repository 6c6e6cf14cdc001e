import { useId } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { formatDateTime } from "@/lib/format";
import {
  useApiClients,
  useClinicUsers,
  useRevokeApiClient,
  useUserAction,
  type ClinicUser,
  type UserAction,
} from "../api/access";
import { AddApiClientForm, AddUserForm } from "./access-forms";

const CONFIRM: Record<UserAction, (u: ClinicUser) => string> = {
  deactivate: (u) => `Deactivate ${u.email}? They are signed out at once and cannot sign in until reactivated.`,
  reactivate: (u) => `Reactivate ${u.email}? They can sign in again.`,
  "totp-reset": (u) =>
    `Reset the authenticator of ${u.email}? They are signed out and must enrol a new authenticator at their next sign-in.`,
};

/**
 * Who has access (admins only): the clinic's users and EHR clients, the forms that add them, the controls that remove it —
 * deactivate / reactivate a user, reset their TOTP, revoke a client with all its tokens. The admin's own
 * account has no controls (the API refuses them: an admin cannot lock themselves out).
 */
export function AccessControl({ selfId, confirm = (m) => window.confirm(m) }: { selfId: string; confirm?: (message: string) => boolean }) {
  const id = useId();
  const users = useClinicUsers();
  const clients = useApiClients();
  const act = useUserAction();
  const revoke = useRevokeApiClient();

  function run(user: ClinicUser, action: UserAction) {
    if (confirm(CONFIRM[action](user))) act.mutate({ userId: user.id, action });
  }

  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Users and EHR clients</h2>
      <p className="muted">
        Add the clinic&apos;s users and the EHRs that read its results; remove access when someone leaves or a
        device is lost: a deactivated user is signed out at once; a revoked EHR client&apos;s tokens stop working at
        once. Every change is in the audit trail.
      </p>
      {users.isPending && <Spinner label="Loading the users…" />}
      {users.isError && <ErrorMessage error={users.error} title="Could not load the users" />}
      {users.data && (
        <div className="table-wrap">
          <table className="table" aria-label="Users">
            <thead>
              <tr>
                <th scope="col">User</th>
                <th scope="col">Role</th>
                <th scope="col">Two-step</th>
                <th scope="col">Status</th>
                <th scope="col">
                  <span className="visually-hidden">Actions</span>
                </th>
              </tr>
            </thead>
            <tbody>
              {users.data.items.map((u) => (
                <tr key={u.id}>
                  <th scope="row">
                    {u.display_name} <span className="muted">{u.email}</span>
                  </th>
                  <td>{u.role}</td>
                  <td>{u.totp_enabled ? "on" : "off"}</td>
                  <td>{u.active ? "active" : `deactivated ${u.deactivated_at ? formatDateTime(u.deactivated_at) : ""}`}</td>
                  <td>
                    {u.id === selfId ? (
                      <span className="muted">you</span>
                    ) : (
                      <>
                        <button
                          type="button"
                          className="button button--secondary"
                          disabled={act.isPending}
                          onClick={() => run(u, u.active ? "deactivate" : "reactivate")}
                        >
                          {u.active ? "Deactivate" : "Reactivate"} <span className="visually-hidden">{u.email}</span>
                        </button>{" "}
                        {u.totp_enabled && (
                          <button
                            type="button"
                            className="button button--secondary"
                            disabled={act.isPending}
                            onClick={() => run(u, "totp-reset")}
                          >
                            Reset authenticator <span className="visually-hidden">of {u.email}</span>
                          </button>
                        )}
                      </>
                    )}
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
      {act.isError && <ErrorMessage error={act.error} title="Could not change the user" />}
      <AddUserForm />
      <h3>EHR API clients</h3>
      {clients.isPending && <Spinner label="Loading the API clients…" />}
      {clients.isError && <ErrorMessage error={clients.error} title="Could not load the API clients" />}
      {clients.data &&
        (clients.data.items.length === 0 ? (
          <p>No EHR clients yet: register one below to give an EHR read access.</p>
        ) : (
          <div className="table-wrap">
            <table className="table" aria-label="EHR API clients">
              <thead>
                <tr>
                  <th scope="col">Client</th>
                  <th scope="col">Scopes</th>
                  <th scope="col">Status</th>
                  <th scope="col">
                    <span className="visually-hidden">Actions</span>
                  </th>
                </tr>
              </thead>
              <tbody>
                {clients.data.items.map((c) => (
                  <tr key={c.id}>
                    <th scope="row">
                      {c.name} <code>{c.client_id}</code>
                    </th>
                    <td>{c.scopes.join(" ")}</td>
                    <td>{c.active ? "active" : `revoked ${c.revoked_at ? formatDateTime(c.revoked_at) : ""}`}</td>
                    <td>
                      {c.active && (
                        <button
                          type="button"
                          className="button button--secondary"
                          disabled={revoke.isPending}
                          onClick={() => {
                            if (confirm(`Revoke ${c.name}? Its secret and every token it holds stop working at once.`))
                              revoke.mutate(c.id);
                          }}
                        >
                          Revoke <span className="visually-hidden">{c.name}</span>
                        </button>
                      )}
                    </td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        ))}
      {revoke.isError && <ErrorMessage error={revoke.error} title="Could not revoke the client" />}
      <AddApiClientForm />
    </section>
  );
}
