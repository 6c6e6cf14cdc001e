// End-to-end: clinic settings in a real browser — save a sensor (MAC → location) and a column template, see an
// invalid template refused with the API's message, then forget both.
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { openBrowser } from "./browser.mjs";
import { startApp } from "./server.mjs";

let app;
let ui;

before(async () => {
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
});

test("sensors and column templates are saved, refused with the API's message, and deleted", async () => {
  const { page } = ui;
  await page.goto(app.baseUrl + "/sign-in?next=/settings");
  await page.getByLabel("E-mail").fill(app.demoLogin.email);
  await page.getByLabel("Password").fill(app.demoLogin.password);
  await page.getByRole("button", { name: "Sign in" }).click();
  await page.getByRole("button", { name: "Sign out" }).waitFor();
  await page.getByRole("link", { name: /settings/i }).first().click();
  await page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor();

  const sensorForm = page.getByRole("form", { name: "Add a sensor" });
  await sensorForm.getByLabel("Device MAC or serial").fill("eb942ced9472");
  await sensorForm.getByLabel("Location").selectOption("left_shank");
  await sensorForm.getByRole("button", { name: "Save the sensor" }).click();
  await page.getByText("EB:94:2C:ED:94:72", { exact: true }).first().waitFor();

  const templateForm = page.getByRole("form", { name: "New column template" });
  await templateForm.getByLabel("Template name").fill("E2E wide");
  await templateForm.getByRole("button", { name: "Save the template" }).click();
  await page.locator("strong", { hasText: "E2E wide" }).waitFor();

  await templateForm.getByLabel("Template name").fill("Broken");
  await templateForm.getByLabel("Mapping (JSON)").fill('{"time_column": "t", "columns": [{"column": "a"}]}');
  await templateForm.getByRole("button", { name: "Save the template" }).click();
  await page.getByText("missing or malformed entry", { exact: false }).waitFor();
  await ui.screenshot("settings");

  await page.getByRole("button", { name: "Forget EB:94:2C:ED:94:72" }).click();
  await page.getByText("No sensors yet.").waitFor();
  await page.getByRole("button", { name: "Delete E2E wide" }).click();
  await page.getByText("No templates yet.").waitFor();
  assert.deepEqual(ui.consoleErrors.filter((e) => !e.includes("422")), []);
});
