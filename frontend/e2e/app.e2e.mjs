// End-to-end: the app as `make run` starts it, in a real browser (Debian chromium via playwright-core).
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { openBrowser } from "./browser.mjs";
import { startApp } from "./server.mjs";
import { signIn } from "./sign-in.mjs";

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

test("the start page offers a signed-out visitor a sign-in link and no system status", async () => {
  const started = performance.now();
  await ui.page.goto(app.baseUrl + "/");
  const signInLink = ui.page.getByRole("main").getByRole("link", { name: "Sign in" });
  await signInLink.waitFor({ timeout: 15_000 });
  const usableMs = performance.now() - started;
  console.log(`start page usable after ${usableMs.toFixed(0)} ms`);
  assert.match(await ui.page.title(), /GaitLab/);
  assert.equal(await ui.page.getByRole("region", { name: "System status" }).count(), 0, "no versions or migration hashes");
  await ui.screenshot("start-page");
  // nobody is signed in (no session cookie): no failed sign-in check in the console, no links that need a sign-in
  assert.deepEqual(ui.consoleErrors, [], `browser console errors: ${ui.consoleErrors.join("\n")}`);
  const nav = ui.page.getByRole("navigation", { name: "Main" });
  assert.equal(await nav.getByRole("link", { name: "Patients" }).count(), 0, "no Patients link signed out");
  assert.equal(await nav.getByRole("link", { name: "Settings" }).count(), 0, "no Settings link signed out");
  await signInLink.click();
  await ui.page.getByRole("heading", { level: 1, name: "Sign in" }).waitFor();
});

test("signed in, the start page shows the system status with the database up", async () => {
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  // on the form the start page's link opened (the test before): that link's target signs in end to end
  assert.equal(new URL(ui.page.url()).pathname, "/sign-in", "the start page's Sign in link did not open the form");
  await signIn(ui.page, null, app.demoLogin);
  await ui.page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  await ui.page.goto(app.baseUrl + "/");
  const status = ui.page.getByRole("region", { name: "System status" });
  await status.getByText("up", { exact: true }).waitFor({ timeout: 15_000 });
  await ui.screenshot("start-page-signed-in");
  await ui.page.getByRole("navigation", { name: "Main" }).getByRole("link", { name: "Patients" }).waitFor();
  assert.deepEqual(ui.consoleErrors, [], `browser console errors: ${ui.consoleErrors.join("\n")}`);
});

test("an unknown client route still serves the app shell", async () => {
  await ui.page.goto(app.baseUrl + "/no/such/page");
  await ui.page.getByRole("navigation").waitFor();
  await ui.screenshot("not-found");
  assert.deepEqual(ui.consoleErrors, []);
});
