// End-to-end: a new admin sets up their authenticator in the web app. The demo admin (TOTP secret printed by
// `gaitlab run`) creates an admin account through the API; that admin signs in with the password alone, is
// refused on the settings page with `totp_required` (the message links to the set-up), enrols on
// /account/authenticator (password, then the key shown on the page, from which this test computes the code
// as an authenticator app would, RFC 6238), signs out, signs in again with a code and manages users.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { newPage, openBrowser } from "./browser.mjs";
import { axeViolations, describeViolations, withAxe } from "./axe.mjs";
import { startApp } from "./server.mjs";
import { demoAdmin, submitPassword } from "./sign-in.mjs";
import { msToNextStep, totp } from "./totp.mjs";

let app;
let ui;

before(async () => {
  app = await startApp();
  ui = await openBrowser();
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
});

/** `Cookie` header value from a response's Set-Cookie headers. */
function cookiesOf(response) {
  return response.headers
    .getSetCookie()
    .map((c) => c.split(";")[0])
    .join("; ");
}

/** The demo admin, signed in through the API with a code, creates another admin (no authenticator yet). */
async function createAdmin(email, password) {
  const demo = demoAdmin(app);
  const login = await fetch(`${app.baseUrl}/api/v1/auth/login`, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ email: demo.email, password: demo.password, totp: totp(demo.secret) }),
  });
  assert.equal(login.status, 200, await login.clone().text());
  const cookie = cookiesOf(login);
  const csrf = /gaitlab_csrf=([^;]+)/.exec(cookie)?.[1];
  assert.ok(csrf, `no CSRF cookie in ${cookie}`);
  const created = await fetch(`${app.baseUrl}/api/v1/users`, {
    method: "POST",
    headers: { "Content-Type": "application/json", Cookie: cookie, "X-CSRF-Token": decodeURIComponent(csrf) },
    body: JSON.stringify({ email, password, display_name: "New Admin", role: "admin" }),
  });
  assert.equal(created.status, 201, await created.clone().text());
}

test("a new admin sets up the authenticator in the web app, signs in again with a code and gets admin rights", async () => {
  const email = "new-admin@gaitlab.local";
  const password = "a long new-admin password";
  await createAdmin(email, password);
  const { page, context, consoleErrors, screenshot } = await newPage(ui.browser);
  await withAxe(context);
  try {
    // the password alone signs an admin without an authenticator in, but without admin rights
    await submitPassword(page, app.baseUrl, { email, password }, { next: "/settings" });
    await page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor();
    const refusal = page.getByRole("alert").filter({ hasText: "Admin rights need a sign-in with a code" }).first();
    await refusal.waitFor();
    await refusal.getByRole("link", { name: "Set up your authenticator" }).click();

    await page.getByRole("heading", { level: 1, name: "Authenticator app" }).waitFor();
    assert.equal(await page.getByRole("link", { name: "Authenticator app" }).getAttribute("href"), "/account/authenticator");
    // the password is checked again before a key is made
    await page.getByLabel("Password").fill("not the password");
    await page.getByRole("button", { name: "Continue" }).click();
    await page.getByRole("alert").filter({ hasText: "Wrong password" }).waitFor();
    await page.getByLabel("Password").fill(password);
    await page.getByRole("button", { name: "Continue" }).click();

    await page.getByRole("img", { name: /QR code/ }).waitFor();
    const shown = await page.locator("code.totp-secret").innerText();
    assert.match(shown, /^([A-Z2-7]{4} )+[A-Z2-7]{1,4}$/, `the key in groups of four: ${shown}`);
    const secret = shown.replace(/\s/g, "");
    const violations = await axeViolations(page);
    assert.deepEqual(violations, [], describeViolations({ "authenticator set-up": violations }));
    await screenshot("authenticator-setup");

    await page.getByLabel("Code from the app").fill(totp(secret));
    await page.getByRole("button", { name: "Confirm" }).click();
    await page.getByRole("status").filter({ hasText: "Admin rights need a new sign-in with a code." }).waitFor();
    await page.getByRole("button", { name: "Sign out and sign in with the code" }).click();

    // the confirmation used this step's code: sign in with the next one
    await page.getByLabel("Authenticator code").waitFor();
    await new Promise((resolve) => setTimeout(resolve, msToNextStep()));
    await page.getByLabel("E-mail").fill(email);
    await page.getByLabel("Password").fill(password);
    await page.getByLabel("Authenticator code").fill(totp(secret));
    await page.getByRole("button", { name: "Sign in" }).click();
    await page.getByRole("button", { name: "Sign out" }).waitFor();
    await page.getByRole("link", { name: /settings/i }).first().click();
    await page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor();
    // admin rights: the users table and the settings forms, no refusal
    await page.getByRole("table", { name: "Users" }).getByText(email).waitFor();
    await page.getByRole("form", { name: "Add a sensor" }).waitFor();
    assert.equal(await page.getByText("Admin rights need a sign-in with a code").count(), 0);
    // the browser logs the 403s of the password-only session and of the refused password, and the 401 of
    // "who is signed in?" after signing out; nothing else
    assert.deepEqual(
      consoleErrors.filter((e) => !e.includes("403") && !e.includes("401")),
      [],
    );
  } finally {
    await context.close();
  }
});
