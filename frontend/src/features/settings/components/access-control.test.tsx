import { screen, waitFor, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it, vi } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { AccessControl } from "./access-control";
import { SettingsView } from "./settings-view";

const SELF = "0b5f9c5e-8a43-4d3a-9a57-0d4f9e6c1a11";
const OTHER = "1c6f9c5e-8a43-4d3a-9a57-0d4f9e6c1a22";
const CLIENT = "2d7f9c5e-8a43-4d3a-9a57-0d4f9e6c1a33";
type UserRow = Record<string, unknown> & { id: string; email: string };
type ClientRow = Record<string, unknown> & { id: string };
const user = (id: string, email: string, over: Record<string, unknown> = {}): UserRow => ({
  id,
  email,
  display_name: email.split("@")[0],
  role: "clinician",
  totp_enabled: false,
  active: true,
  deactivated_at: null,
  created_at: "2026-03-01T10:00:00+00:00",
  ...over,
});
const client: ClientRow = {
  id: CLIENT,
  client_id: "gl_abc",
  name: "Hospital EHR",
  scopes: ["patient/*.read"],
  active: true,
  revoked_at: null,
  created_at: "2026-03-01T10:00:00+00:00",
};

function backend() {
  const posts: string[] = [];
  let other = user(OTHER, "ana@clinic.test", { totp_enabled: true });
  let ehr = client;
  const fetchMock = mockFetch((request) => {
    const url = new URL(request.url);
    if (request.method === "POST") {
      posts.push(url.pathname);
      if (url.pathname.endsWith("/deactivate")) other = { ...other, active: false, deactivated_at: "2026-03-02T09:00:00+00:00" };
      if (url.pathname.endsWith("/reactivate")) other = { ...other, active: true, deactivated_at: null };
      if (url.pathname.endsWith("/totp-reset")) other = { ...other, totp_enabled: false };
      if (url.pathname.endsWith("/revoke")) {
        ehr = { ...ehr, active: false, revoked_at: "2026-03-02T09:00:00+00:00" };
        return Promise.resolve(jsonResponse(ehr));
      }
      return Promise.resolve(jsonResponse(other));
    }
    if (url.pathname === "/api/v1/users")
      return Promise.resolve(jsonResponse({ items: [user(SELF, "me@clinic.test", { role: "admin", totp_enabled: true }), other] }));
    if (url.pathname === "/api/v1/api-clients") return Promise.resolve(jsonResponse({ items: [ehr] }));
    return Promise.resolve(jsonResponse({ error: "not_found", detail: "no" }, 404));
  });
  return { posts, fetchMock };
}

describe("AccessControl", () => {
  it("deactivates, reactivates and resets the TOTP of another user, after a confirmation", async () => {
    const { posts } = backend();
    const confirm = vi.fn(() => true);
    renderWithProviders(<AccessControl selfId={SELF} confirm={confirm} />);
    const table = await screen.findByRole("table", { name: "Users" });
    const row = within(table).getByRole("row", { name: /ana@clinic\.test/ });
    const you = within(table).getByRole("row", { name: /me@clinic\.test/ });
    expect(within(you).queryByRole("button")).not.toBeInTheDocument(); // no way to lock yourself out

    const ui = userEvent.setup();
    await ui.click(within(row).getByRole("button", { name: "Deactivate ana@clinic.test" }));
    expect(confirm).toHaveBeenCalledWith(expect.stringContaining("signed out at once"));
    expect(await within(row).findByRole("button", { name: "Reactivate ana@clinic.test" })).toBeInTheDocument();
    expect(within(row).getByText(/^deactivated/)).toBeInTheDocument();
    await ui.click(within(row).getByRole("button", { name: "Reactivate ana@clinic.test" }));
    await ui.click(await within(row).findByRole("button", { name: "Reset authenticator of ana@clinic.test" }));
    await waitFor(() => {
      expect(within(row).queryByRole("button", { name: /Reset authenticator/ })).not.toBeInTheDocument();
    });
    expect(posts).toEqual([
      `/api/v1/users/${OTHER}/deactivate`,
      `/api/v1/users/${OTHER}/reactivate`,
      `/api/v1/users/${OTHER}/totp-reset`,
    ]);
  });

  it("revokes an EHR client, and does nothing when the confirmation is declined", async () => {
    const { posts } = backend();
    let answer = false;
    renderWithProviders(<AccessControl selfId={SELF} confirm={() => answer} />);
    const table = await screen.findByRole("table", { name: "EHR API clients" });
    const ui = userEvent.setup();
    await ui.click(within(table).getByRole("button", { name: "Revoke Hospital EHR" }));
    expect(posts).toEqual([]);
    answer = true;
    await ui.click(within(table).getByRole("button", { name: "Revoke Hospital EHR" }));
    expect(await within(table).findByText(/^revoked/)).toBeInTheDocument();
    expect(within(table).queryByRole("button")).not.toBeInTheDocument();
    expect(posts).toEqual([`/api/v1/api-clients/${CLIENT}/revoke`]);
  });

  it("adds a user: e-mail, name, a first password of at least 12 characters and a role", async () => {
    const bodies: unknown[] = [];
    let users = [user(SELF, "me@clinic.test", { role: "admin", totp_enabled: true })];
    mockFetch(async (request) => {
      const url = new URL(request.url);
      if (request.method === "POST" && url.pathname === "/api/v1/users") {
        const body = (await request.json()) as { email: string; display_name: string; role: string };
        bodies.push(body);
        const created = user(OTHER, body.email, { display_name: body.display_name, role: body.role });
        users = [...users, created];
        return jsonResponse(created, 201);
      }
      if (url.pathname === "/api/v1/users") return jsonResponse({ items: users });
      return jsonResponse({ items: [] });
    });
    const { queryClient } = renderWithProviders(<AccessControl selfId={SELF} />);
    const form = await screen.findByRole("form", { name: "Add a user" });
    const ui = userEvent.setup();
    const add = within(form).getByRole("button", { name: "Add the user" });
    expect(add).toBeEnabled(); // checked on submit: a disabled button would say nothing and drop the focus
    expect(within(form).getByRole("status")).toBeEmptyDOMElement(); // always there, so its text is announced
    await ui.type(within(form).getByLabelText("E-mail"), "ben.clinic.test");
    await ui.type(within(form).getByLabelText("First password"), "short");
    await ui.click(add);
    expect(bodies).toEqual([]);
    // each missing part said under its field, the focus on the first one
    const emailField = within(form).getByLabelText("E-mail");
    expect(emailField).toHaveFocus();
    expect(emailField).toHaveAttribute("aria-invalid", "true");
    expect(emailField).toHaveAccessibleDescription("Enter their e-mail address (it needs an @).");
    expect(within(form).getByLabelText("Name")).toHaveAccessibleDescription("Enter their name.");
    const passwordField = within(form).getByLabelText("First password");
    expect(passwordField).toHaveAttribute("aria-invalid", "true"); // the API refuses fewer than 12 characters
    expect(passwordField).toHaveAccessibleDescription(/at least 12 characters/);
    expect(within(form).getByText(/at least 12 characters/)).toHaveClass("field-error");
    await ui.clear(emailField);
    await ui.type(emailField, "ben@clinic.test");
    await ui.type(within(form).getByLabelText("Name"), "Dr Ben Example");
    await ui.type(passwordField, "-but-long-now");
    await ui.selectOptions(within(form).getByLabelText("Role"), "viewer");
    await ui.click(add);
    expect(await within(form).findByRole("status")).toHaveTextContent("ben@clinic.test can now sign in with that password.");
    expect(bodies).toEqual([
      { email: "ben@clinic.test", display_name: "Dr Ben Example", password: "short-but-long-now", role: "viewer" },
    ]);
    const table = screen.getByRole("table", { name: "Users" });
    expect(await within(table).findByRole("row", { name: /ben@clinic\.test/ })).toHaveTextContent("viewer");
    // the first password is not kept in the mutation cache
    expect(queryClient.getMutationCache().getAll()).toEqual([]);
  });

  it("says why a user could not be added (the API's message)", async () => {
    mockFetch((request) => {
      if (request.method === "POST")
        return Promise.resolve(jsonResponse({ error: "conflict", detail: "a user with the e-mail ben@clinic.test already exists" }, 409));
      return Promise.resolve(jsonResponse({ items: [] }));
    });
    const { queryClient } = renderWithProviders(<AccessControl selfId={SELF} />);
    const form = await screen.findByRole("form", { name: "Add a user" });
    const ui = userEvent.setup();
    await ui.type(within(form).getByLabelText("E-mail"), "ben@clinic.test");
    await ui.type(within(form).getByLabelText("Name"), "Ben");
    await ui.type(within(form).getByLabelText("First password"), "twelve-chars-ok");
    await ui.click(within(form).getByRole("button", { name: "Add the user" }));
    expect(await within(form).findByRole("alert")).toHaveTextContent(/Could not add the user.*already exists/);
    // the refused attempt's password is not kept in the mutation cache either
    expect(queryClient.getMutationCache().getAll()).toEqual([]);
  });

  it("registers an EHR client and shows its id and secret once, with the token request", async () => {
    const bodies: unknown[] = [];
    let clients: ClientRow[] = [];
    mockFetch(async (request) => {
      const url = new URL(request.url);
      if (request.method === "POST" && url.pathname === "/api/v1/api-clients") {
        bodies.push(await request.json());
        const row = { ...client, name: "Ward EHR", client_id: "gl_0123abcd" };
        clients = [row];
        return jsonResponse({ ...row, client_secret: "s3cr3t-shown-once" }, 201);
      }
      if (url.pathname === "/api/v1/api-clients") return jsonResponse({ items: clients });
      return jsonResponse({ items: [] });
    });
    const { queryClient } = renderWithProviders(<AccessControl selfId={SELF} />);
    expect(await screen.findByText(/No EHR clients yet: register one below/)).toBeInTheDocument();
    const form = screen.getByRole("form", { name: "Register an EHR client" });
    const ui = userEvent.setup();
    const register = within(form).getByRole("button", { name: "Register the client" });
    await ui.click(register); // no name yet: said under the field, nothing sent
    const nameField = within(form).getByLabelText("Name of the EHR or integration");
    expect(nameField).toHaveFocus();
    expect(nameField).toHaveAccessibleDescription(/Enter a name for the client/);
    expect(bodies).toEqual([]);
    await ui.type(nameField, "Ward EHR");
    await ui.click(register);
    // a plain region (the secret is not read out by a live region); the focus goes to its heading
    const shown = await within(form).findByRole("region", { name: "New EHR client credentials" });
    expect(within(shown).getByRole("heading", { name: "New EHR client credentials" })).toHaveFocus();
    expect(within(form).queryByRole("status")).not.toBeInTheDocument();
    expect(shown).toHaveTextContent("Copy the secret now: it is shown only once.");
    expect(shown).toHaveTextContent("gl_0123abcd");
    expect(shown).toHaveTextContent("s3cr3t-shown-once");
    expect(shown).toHaveTextContent("/api/v1/oauth/token grant_type=client_credentials scope=patient/*.read");
    expect(bodies).toEqual([{ name: "Ward EHR", scopes: ["patient/*.read"] }]);
    const table = await screen.findByRole("table", { name: "EHR API clients" });
    expect(within(table).getByRole("button", { name: "Revoke Ward EHR" })).toBeInTheDocument();
    // on screen only: the secret is not in the mutation cache, and "Done, I copied it" removes it
    expect(queryClient.getMutationCache().getAll()).toEqual([]);
    await ui.click(within(form).getByRole("button", { name: "Done, I copied it" }));
    expect(screen.queryByText("s3cr3t-shown-once")).not.toBeInTheDocument();
  });

  it("is on the settings page for admins only", async () => {
    const { fetchMock } = backend();
    const me = { id: SELF, clinic_id: "c", email: "x@clinic.test", display_name: "x", role: "clinician", mfa: false };
    fetchMock.mockImplementation((request: Request) =>
      Promise.resolve(jsonResponse(request.url.endsWith("/api/v1/auth/me") ? me : { items: [] })),
    );
    renderWithProviders(<SettingsView />);
    expect(await screen.findByRole("note")).toBeInTheDocument();
    expect(screen.queryByRole("heading", { name: "Users and EHR clients" })).not.toBeInTheDocument();
    expect(fetchMock.mock.calls.some(([r]) => new URL(r.url).pathname === "/api/v1/users")).toBe(false);
  });
});
