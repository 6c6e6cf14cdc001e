// Signing in through the app's sign-in form, as a user does (the e2e tests' one way in).
import assert from "node:assert/strict";
import { totp } from "./totp.mjs";

/** The demo admin `gaitlab run` printed: `{ email, password, secret }` (the TOTP secret, base32). */
export function demoAdmin(app) {
  const admin = /demo admin: (\S+) \/ (\S+) \/ TOTP secret ([A-Z2-7]+)/.exec(app.log());
  assert.ok(admin, "gaitlab run printed no demo admin");
  const [, email, password, secret] = admin;
  return { email, password, secret };
}

/**
 * Opens /sign-in (`next`: the page to go to afterwards), fills in the e-mail and password and presses "Sign in"
 * (`tap`: a touch screen's tap). Does not wait for the answer. `baseUrl` null: the sign-in form is already open
 * (reached through a link), it is filled in where it is.
 */
export async function submitPassword(page, baseUrl, { email, password }, { next = "", tap = false } = {}) {
  if (baseUrl !== null) await page.goto(baseUrl + "/sign-in" + (next ? `?next=${next}` : ""));
  await page.getByLabel("E-mail").fill(email);
  await page.getByLabel("Password").fill(password);
  await press(page.getByRole("button", { name: "Sign in" }), tap);
}

/**
 * Signs `page` in as `user` (`{ email, password }`, with `secret` when the account has an authenticator: its
 * code is then given where the form asks for it) and waits until the app has left the sign-in page. `baseUrl`
 * null: on the sign-in form already open (see submitPassword).
 */
export async function signIn(page, baseUrl, user, options = {}) {
  await submitPassword(page, baseUrl, user, options);
  if (user.secret) {
    await page.getByLabel("Authenticator code").fill(totp(user.secret));
    await press(page.getByRole("button", { name: "Sign in" }), options.tap);
  }
  await page.waitForURL((url) => url.pathname !== "/sign-in");
}

function press(locator, tap) {
  return tap ? locator.tap() : locator.click();
}
