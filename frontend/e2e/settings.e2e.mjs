// End-to-end: clinic settings in a real browser. The demo clinician sees them read-only (only admins change
// settings); the demo admin signs in with a TOTP code (RFC 6238, computed here from the secret `gaitlab run`
// prints; a wrong code first, which the page names as such), saves a sensor (MAC → location) and a column template (a form filled from a sample file), sees an invalid template refused with the
// API's message, then forgets both.
import assert from "node:assert/strict";
import { mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";
import { newPage, openBrowser } from "./browser.mjs";
import { startApp } from "./server.mjs";
import { demoAdmin, submitPassword } from "./sign-in.mjs";
import { msToNextStep, totp } from "./totp.mjs";
import { axeViolations, describeViolations, withAxe } from "./axe.mjs";

let app;
let ui;

/** A small wide CSV (pd-fog-apdm's column names: time, then imu_ankle_{l,r}_{a,g}{x,y,z}, a label). */
function wideSample() {
  const axes = ["ax", "ay", "az", "gx", "gy", "gz"];
  const header = ["time", ...["l", "r"].flatMap((side) => axes.map((a) => `imu_ankle_${side}_${a}`)), "freeze_label"];
  const rows = Array.from({ length: 20 }, (_, i) => [(i / 128).toFixed(4), ...axes.flatMap(() => ["0.10", "9.70"]), "0"].join(","));
  const path = join(mkdtempSync(join(tmpdir(), "gaitlab-e2e-wide-")), "e2e-wide.csv");
  writeFileSync(path, [header.join(","), ...rows].join("\n") + "\n");
  return path;
}

test("the TOTP helper matches RFC 6238's test vector", () => {
  // RFC 6238 appendix B, SHA-1: secret "12345678901234567890", T = 59 s → 94287082 (8 digits) → 287082.
  assert.equal(totp("GEZDGNBVGY3TQOJQGEZDGNBVGY3TQOJQ", 59_000), "287082");
});

before(async () => {
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
});

/** Signs `user` in through the form and opens the settings; an admin (`user.secret`) gives a wrong code first. */
async function signInToSettings(page, user) {
  await submitPassword(page, app.baseUrl, user, { next: "/settings" });
  const { secret } = user;
  if (secret) {
    // Without a code the answer is the one of a wrong password (no password oracle); the code field appears.
    await page.getByRole("alert").filter({ hasText: "authenticator code" }).waitFor();
    // A wrong code is said to be the code's fault (issue 23 item 14), and the field is ready for another.
    const valid = new Set([-30_000, 0, 30_000].map((dt) => totp(secret, Date.now() + dt)));
    const wrong = ["000000", "111111", "222222", "333333"].find((c) => !valid.has(c));
    await page.getByLabel("Authenticator code").fill(wrong);
    await page.getByRole("button", { name: "Sign in" }).click();
    await page.getByRole("alert").filter({ hasText: "Wrong authenticator code" }).waitFor();
    await page.getByLabel("Authenticator code").fill(totp(secret));
    await page.getByRole("button", { name: "Sign in" }).click();
  }
  await page.getByRole("button", { name: "Sign out" }).waitFor();
  await page.getByRole("link", { name: /settings/i }).first().click();
  await page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor();
}

test("a clinician sees the settings read-only, with the reason", async () => {
  const { page } = ui;
  await signInToSettings(page, app.demoLogin);
  await page.getByText("Only clinic admins can change settings.").waitFor();
  await page.getByRole("heading", { name: "Sensors (MAC address → location)" }).waitFor();
  await page.getByRole("heading", { name: "Column-mapping templates" }).waitFor();
  assert.equal(await page.getByRole("form", { name: "Add a sensor" }).count(), 0);
  assert.equal(await page.getByRole("form", { name: "New column template" }).count(), 0);
  await ui.screenshot("settings-read-only");
  await page.getByRole("button", { name: "Sign out" }).click();
  await page.getByLabel("E-mail").waitFor();
  assert.deepEqual(ui.consoleErrors, []);
});

test("an admin saves sensors and column templates, sees refusals with the API's message, and deletes", async () => {
  const { page, consoleErrors, context, screenshot } = await newPage(ui.browser);
  await withAxe(context);
  try {
    await signInToSettings(page, demoAdmin(app));
    assert.equal(await page.getByText("Only clinic admins can change settings.").count(), 0);
    // The admin's editable view (forms, buttons) under the same accessibility rules as the other pages.
    const violations = await axeViolations(page);
    assert.deepEqual(violations, [], describeViolations({ "settings (admin)": violations }));

    const sensorForm = page.getByRole("form", { name: "Add a sensor" });
    await sensorForm.getByLabel("Device MAC or serial").fill("eb942ced9472");
    await sensorForm.getByLabel("Location").selectOption("left_shank");
    await sensorForm.getByRole("button", { name: "Save the sensor" }).click();
    await page.getByText("EB:94:2C:ED:94:72", { exact: true }).first().waitFor();

    // the template is a form filled from a sample file's header, with a preview of its first rows
    const templateForm = page.getByRole("form", { name: "New column template" });
    await templateForm.getByLabel("Template name").fill("E2E wide");
    await templateForm.getByLabel(/^Sample file/).setInputFiles(wideSample());
    const preview = templateForm.getByRole("table", { name: "First rows of e2e-wide.csv (14 columns)" });
    await preview.waitFor();
    assert.equal(await preview.locator("tbody tr").count(), 5);
    assert.equal(await templateForm.getByLabel("Time column").inputValue(), "time");
    assert.equal(await templateForm.getByLabel("Sensor of row 1", { exact: true }).inputValue(), "left_shank");
    assert.equal(await templateForm.getByLabel("Sensor of row 12", { exact: true }).inputValue(), "right_shank");
    await screenshot("settings-template-form");
    await templateForm.getByRole("button", { name: "Save the template" }).click();
    await page.locator("strong", { hasText: "E2E wide" }).waitFor();
    assert.match(await page.locator("li", { hasText: "E2E wide" }).innerText(), /2 sensors \(left_shank, right_shank\) · time: time \(s\)/);

    // a column mapped twice passes the form's own checks and is refused by the API, with its message
    await templateForm.getByLabel("Template name").fill("Broken");
    await templateForm.getByRole("button", { name: "Add a column" }).click();
    await templateForm.getByLabel("Column of row 13", { exact: true }).fill("again_acc_x");
    await templateForm.getByLabel("Sensor of row 13", { exact: true }).selectOption("left_shank");
    await templateForm.getByRole("button", { name: "Save the template" }).click();
    await page.getByText("left_shank acc_x mapped twice", { exact: false }).waitFor();
    await screenshot("settings");

    await page.getByRole("button", { name: "Forget EB:94:2C:ED:94:72" }).click();
    await page.getByText("No sensors yet.").waitFor();
    await page.getByRole("button", { name: "Delete E2E wide" }).click();
    await page.getByText("No templates yet.").waitFor();
    // the browser logs the 401 asking for the code and the 422 of the broken template; nothing else
    assert.deepEqual(
      consoleErrors.filter((e) => !e.includes("422") && !e.includes("401")),
      [],
    );
  } finally {
    await context.close();
  }
});

test("an admin deactivates a user, who then cannot sign in, and reactivates them (issue 22 item 8)", async () => {
  const clinician = app.demoLogin.email;
  const { page, context } = await newPage(ui.browser);
  const other = await newPage(ui.browser);
  page.on("dialog", (dialog) => void dialog.accept()); // the confirmation before removing access
  try {
    // A TOTP code is accepted once per 30-s step: wait for a step the previous test did not use.
    await new Promise((resolve) => setTimeout(resolve, msToNextStep()));
    await signInToSettings(page, demoAdmin(app));
    const users = page.getByRole("table", { name: "Users" });
    await users.getByRole("button", { name: `Deactivate ${clinician}` }).click();
    await users.getByRole("button", { name: `Reactivate ${clinician}` }).waitFor();

    await submitPassword(other.page, app.baseUrl, app.demoLogin);
    await other.page.getByRole("alert").filter({ hasText: "Sign-in failed" }).waitFor();

    await users.getByRole("button", { name: `Reactivate ${clinician}` }).click();
    await users.getByRole("button", { name: `Deactivate ${clinician}` }).waitFor();
    await other.page.getByRole("button", { name: "Sign in" }).click();
    await other.page.getByRole("button", { name: "Sign out" }).waitFor();
  } finally {
    await other.context.close();
    await context.close();
  }
});
