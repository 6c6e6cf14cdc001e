// End-to-end: the app as `make run` starts it, in a real browser (Debian chromium via playwright-core).
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { openBrowser } from "./browser.mjs";
import { startApp } from "./server.mjs";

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

test("the start page loads and reports the database as up", async () => {
  const started = performance.now();
  await ui.page.goto(app.baseUrl + "/");
  await ui.page.getByText("up", { exact: true }).waitFor({ timeout: 15_000 });
  const usableMs = performance.now() - started;
  console.log(`start page usable after ${usableMs.toFixed(0)} ms`);
  assert.match(await ui.page.title(), /GaitLab/);
  await ui.screenshot("start-page");
  assert.deepEqual(ui.consoleErrors, [], `browser console errors: ${ui.consoleErrors.join("\n")}`);
});

test("an unknown client route still serves the app shell", async () => {
  await ui.page.goto(app.baseUrl + "/no/such/page");
  await ui.page.getByRole("navigation").waitFor();
  await ui.screenshot("not-found");
  assert.deepEqual(ui.consoleErrors, []);
});
