// End-to-end on a phone (390×844, touch), against the app as `make run` starts it (demo clinic seed): every
// main page fits the screen's width — no sideways scrolling, no card cut at the right edge. Before the fix the
// session page was 443 px wide (its one-column grid grew to the step table's width), the upload page 454 px
// (the file inputs' own width) and Settings 839 px (visually hidden labels of a scrolling table, positioned
// against the page).
/* global document, window */
import assert from "node:assert/strict";
import { after, before, test } from "node:test";
import { chartsReady, newPage, noConsoleErrors, openBrowser } from "./browser.mjs";
import { startApp } from "./server.mjs";
import { demoAdmin, signIn } from "./sign-in.mjs";

const PHONE = { width: 390, height: 844 };

let app;
let ui;
const demo = {};

async function getJson(page, path) {
  const res = await page.request.get(app.baseUrl + path);
  assert.equal(res.status(), 200, `GET ${path}`);
  return res.json();
}

before(async () => {
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
  const { page } = ui;
  await signIn(page, app.baseUrl, app.demoLogin);
  await page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  const patient = (await getJson(page, "/api/v1/patients?limit=50")).items.find((p) => p.mrn === "DEMO-0001");
  assert.ok(patient, "demo patient seeded");
  const visit = (await getJson(page, `/api/v1/patients/${patient.id}/visits`)).items[0];
  const recording = (await getJson(page, `/api/v1/visits/${visit.id}/recordings`)).items[0];
  const deadline = Date.now() + 120_000;
  for (;;) {
    const done = (await getJson(page, `/api/v1/recordings/${recording.id}/analyses`)).items.find((a) => a.status === "done");
    if (done) {
      Object.assign(demo, { patient, visit, recording, analysis: done });
      break;
    }
    assert.ok(Date.now() < deadline, "the demo analysis did not finish");
    await new Promise((r) => setTimeout(r, 500));
  }
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
});

/** What sticks out sideways: the page's scroll width and the elements whose right edge passes the screen's. */
async function sideways(page) {
  return page.evaluate(() => {
    const width = window.innerWidth;
    const scroll = document.scrollingElement.scrollWidth;
    if (scroll <= width) return null;
    const over = [...document.querySelectorAll("body *")].filter((el) => el.getBoundingClientRect().right > width + 1);
    const leaves = over.filter((el) => ![...el.children].some((c) => over.includes(c)));
    const name = (el) => `${el.tagName.toLowerCase()}${el.className ? `.${String(el.className).split(" ")[0]}` : ""}`;
    return `${String(scroll)} px content in ${String(width)} px: ${leaves.slice(0, 4).map(name).join(", ")}`;
  });
}

test("phone 390×844: every main page fits the width (no sideways scrolling)", async () => {
  const pages = [
    { path: "/patients", ready: (p) => p.getByRole("link", { name: demo.patient.name }).waitFor() },
    { path: "/patients/new", ready: (p) => p.getByRole("button", { name: "Create patient" }).waitFor() },
    { path: `/patients/${demo.patient.id}`, ready: (p) => chartsReady(p, 4) },
    { path: `/visits/${demo.visit.id}`, ready: (p) => p.getByRole("heading", { name: demo.recording.filename }).waitFor() },
    { path: `/visits/${demo.visit.id}/upload`, ready: (p) => p.getByRole("heading", { name: "1. Recording files" }).waitFor() },
    { path: `/analyses/${demo.analysis.id}`, ready: (p) => chartsReady(p, 4) },
    { path: `/patients/${demo.patient.id}/report`, ready: (p) => chartsReady(p, 1) },
    { path: "/settings", ready: (p) => p.getByRole("heading", { name: "Column-mapping templates" }).waitFor() },
  ];
  // a phone browser widens its layout viewport to the content (isMobile): measure against the screen instead
  const phone = await newPage(ui.browser, { viewport: PHONE, hasTouch: true, storageState: await ui.context.storageState() });
  try {
    const problems = [];
    for (const p of pages) {
      await phone.page.goto(app.baseUrl + p.path);
      await p.ready(phone.page);
      const issue = await sideways(phone.page);
      if (issue) problems.push(`${p.path}: ${issue}`);
      await phone.screenshot(`phone${p.path.replaceAll("/", "-")}`);
    }
    assert.deepEqual(problems, [], `pages wider than a phone:\n${problems.join("\n")}`);
    noConsoleErrors(phone.consoleErrors);
  } finally {
    await phone.context.close();
  }
});

test("phone 390×844: the admin's settings (users, EHR clients, templates) fit the width", async () => {
  const phone = await newPage(ui.browser, { viewport: PHONE, hasTouch: true });
  try {
    const { page } = phone;
    await signIn(page, app.baseUrl, demoAdmin(app), { next: "/settings", tap: true });
    await page.getByRole("table", { name: "Users" }).waitFor();
    await page.getByRole("heading", { name: "Column-mapping templates" }).waitFor();
    await phone.screenshot("phone-settings-admin");
    assert.equal(await sideways(page), null, "the admin's settings page scrolls sideways on a phone");
    // the failed first sign-in (no code yet) is the only console error: the API's 401
    noConsoleErrors(phone.consoleErrors.filter((e) => !e.includes("401")));
  } finally {
    await phone.context.close();
  }
});
