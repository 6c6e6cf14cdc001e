// End-to-end: the clinician's workflow without dead ends (issue 23 items 1–3), against the app as `make run`
// starts it. A failed analysis is retried from the wizard and from the visit page; a recording never analysed
// is analysed from the visit page; the same bytes uploaded for another patient name that patient and need an
// explicit choice (the API refuses the analysis without it); a patient's body size is edited and their visits
// re-analysed. The walk is a real HuGaDB recording from ../shared/data when it is there (else a simulated one).
/* global document */
import assert from "node:assert/strict";
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { after, before, test } from "node:test";
import { chartsReady, noConsoleErrors, openBrowser } from "./browser.mjs";
import { simulatedCsv, startApp } from "./server.mjs";
import { signIn } from "./sign-in.mjs";

const REAL_WALK = resolve(import.meta.dirname, "..", "..", "..", "shared", "data", "hugadb", "HuGaDB_v1_walking_01_00.txt");

let app;
let ui;
let tmp;
let walkPath;
let shortPath;
const state = {};

/** 2.5 s of a simulated recording: it imports (≥ 2 s) but its analysis fails (not a walk). */
function shortCsv(path, from) {
  const lines = readFileSync(from, "utf8").split("\n");
  const header = lines[0].split(",");
  const t = header.indexOf("time_s");
  writeFileSync(path, [lines[0], ...lines.slice(1).filter((l) => l && Number(l.split(",")[t]) <= 2.5)].join("\n") + "\n");
  return path;
}

async function csrf(page) {
  const cookie = (await page.context().cookies()).find((c) => c.name === "gaitlab_csrf");
  return { "X-CSRF-Token": cookie?.value ?? "" };
}

async function post(page, path, data) {
  const res = await page.request.post(app.baseUrl + path, { data, headers: await csrf(page) });
  return { status: res.status(), body: await res.json() };
}

async function uploadFile(page, visitId, path) {
  const name = path.split("/").pop();
  const res = await page.request.post(`${app.baseUrl}/api/v1/visits/${visitId}/recordings?filename=${encodeURIComponent(name)}`, {
    data: readFileSync(path),
    headers: { ...(await csrf(page)), "Content-Type": "application/octet-stream" },
  });
  assert.ok([200, 201].includes(res.status()), `upload ${name}: ${res.status()}`);
  return res.json();
}

async function patientWithVisit(page, mrn, name, when) {
  const patient = await post(page, "/api/v1/patients", { mrn, name, height_m: 1.7 });
  assert.equal(patient.status, 201);
  const visit = await post(page, `/api/v1/patients/${patient.body.id}/visits`, { visit_at: when, condition: "medication OFF" });
  assert.equal(visit.status, 201);
  return { patient: patient.body, visitId: visit.body.id };
}

async function analysesOf(page, recordingId) {
  return (await (await page.request.get(`${app.baseUrl}/api/v1/recordings/${recordingId}/analyses`)).json()).items;
}

before(async () => {
  tmp = mkdtempSync(join(tmpdir(), "gaitlab-e2e-flow-"));
  const simulated = simulatedCsv(join(tmp, "walk.csv"), 5);
  shortPath = shortCsv(join(tmp, "too-short.csv"), simulated);
  walkPath = existsSync(REAL_WALK) ? REAL_WALK : simulated;
  if (walkPath !== REAL_WALK) console.log(`${REAL_WALK} not found: the simulated walk stands in for it`);
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
  const { page } = ui;
  await signIn(page, app.baseUrl, app.demoLogin);
  await page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  state.a = await patientWithVisit(page, `FLOW-A-${Date.now()}`, "Wanda Workflow", "2026-03-02T09:30:00+00:00");
  state.b = await patientWithVisit(page, `FLOW-B-${Date.now()}`, "Boris Bystander", "2026-03-05T14:00:00+00:00");
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

test("a failed analysis can be retried in the wizard, with another configuration", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/visits/${state.a.visitId}/upload`);
  await page.getByLabel("Choose files or a zip").setInputFiles(shortPath);
  await page.getByRole("button", { name: "Upload", exact: true }).click();
  await page.getByRole("heading", { name: "3. Sensors found — confirm their locations" }).waitFor({ timeout: 60_000 });
  await page.getByRole("button", { name: "Start the analysis" }).click();
  const failed = page.getByRole("alert").filter({ hasText: "The analysis failed" });
  await failed.waitFor({ timeout: 120_000 });
  // not a dead end: the choices are open again and a retry is offered
  const retry = page.getByRole("button", { name: "Retry the analysis" });
  assert.equal(await retry.isEnabled(), true);
  const two = page.getByRole("radio", { name: /^2 sensors/ });
  assert.equal(await two.isEnabled(), true, "the configuration can be changed for the retry");
  await two.check();
  await ui.screenshot("workflow-wizard-failed");
  await retry.click();
  await page.getByRole("button", { name: "Retry the analysis" }).waitFor({ state: "detached" });
  await page.getByRole("button", { name: "Retry the analysis" }).waitFor({ timeout: 120_000 }); // fails again
  const recordingId = (await (await page.request.get(`${app.baseUrl}/api/v1/visits/${state.a.visitId}/recordings`)).json()).items[0].id;
  const runs = await analysesOf(page, recordingId);
  assert.deepEqual(runs.map((a) => [a.sensors, a.status]), [[2, "failed"], [4, "failed"]], "the retry is a new analysis with its configuration");
  state.shortRecordingId = recordingId;
  noConsoleErrors(ui.consoleErrors);
});

test("the visit page offers Retry for a failed analysis and Analyse for a recording never analysed", async () => {
  const { page } = ui;
  await uploadFile(page, state.a.visitId, walkPath); // uploaded, not analysed (left half-way)
  await page.goto(`${app.baseUrl}/visits/${state.a.visitId}`);
  await page.getByRole("heading", { name: "Recordings" }).waitFor();
  const walk = page.locator("article.recording", { has: page.getByRole("heading", { name: walkPath.split("/").pop() }) });
  const short = page.locator("article.recording", { has: page.getByRole("heading", { name: "too-short.csv" }) });
  await walk.getByText("Not analysed yet.").waitFor();
  const analyse = walk.getByRole("button", { name: "Analyse · 4 sensors · improved estimator" });
  const retry = short.getByRole("button", { name: "Retry · 2 sensors · improved estimator" });
  await analyse.waitFor();
  await retry.waitFor();
  await ui.screenshot("workflow-visit-dead-ends");
  // Retry re-runs the failed configuration (it fails again: the file is too short to be a walk)
  await retry.click();
  await short.getByText(/2 sensors · improved estimator · (queued|running|failed)/).first().waitFor();
  await short.getByRole("button", { name: "Retry · 2 sensors · improved estimator" }).waitFor({ timeout: 120_000 });
  assert.equal((await analysesOf(page, state.shortRecordingId)).length, 3);
  // Analyse starts the recommended configuration, and the session opens from the list
  await analyse.click();
  await walk.getByRole("link", { name: "4 sensors · improved estimator" }).waitFor();
  await walk.getByText("4 sensors · improved estimator · done").waitFor({ timeout: 120_000 });
  assert.equal(await walk.getByRole("button", { name: /^Analyse/ }).count(), 0, "no offer once an analysis is done");
  state.walkRecordingId = (await (await page.request.get(`${app.baseUrl}/api/v1/visits/${state.a.visitId}/recordings`)).json()).items.find(
    (r) => r.id !== state.shortRecordingId,
  ).id;
  noConsoleErrors(ui.consoleErrors);
});

test("the same bytes uploaded for another patient name that patient and visit and need an explicit choice", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/visits/${state.b.visitId}/upload`);
  await page.getByLabel("Choose files or a zip").setInputFiles(walkPath);
  await page.getByRole("button", { name: "Upload", exact: true }).click();
  const warning = page.getByRole("alert").filter({ hasText: "This file belongs to another patient" });
  await warning.waitFor({ timeout: 60_000 });
  const text = await warning.innerText();
  assert.match(text, /Wanda Workflow \(MRN FLOW-A-\d+\)/);
  assert.match(text, /medication OFF/);
  assert.match(text, /2026/);
  assert.equal(await warning.getByRole("link", { name: "that visit" }).getAttribute("href"), `/visits/${state.a.visitId}`);
  const start = page.getByRole("button", { name: "Start the analysis" });
  assert.equal(await start.isDisabled(), true, "no analysis without a choice");
  // the file name wraps inside its cell instead of running over the format beside it, also on a tablet
  for (const width of [1280, 768]) {
    await page.setViewportSize({ width, height: 1024 });
    const [file, format] = await page.evaluate(() =>
      ["File", "Format"].map((label) => {
        const dt = [...document.querySelectorAll(".facts dt")].find((d) => d.textContent === label);
        const dd = dt.nextElementSibling;
        const r = dd.getBoundingClientRect();
        return { left: r.left, right: Math.max(r.right, r.left + dd.scrollWidth), top: r.top, bottom: r.bottom };
      }),
    );
    const apart = file.right <= format.left || format.right <= file.left || file.bottom <= format.top || format.bottom <= file.top;
    assert.ok(apart, `at ${String(width)} px the file name ${JSON.stringify(file)} overlaps the format ${JSON.stringify(format)}`);
  }
  await page.setViewportSize({ width: 1280, height: 900 });
  await ui.screenshot("workflow-other-patient");
  // the server refuses it too, naming the patient
  const refused = await post(page, `/api/v1/recordings/${state.walkRecordingId}/analyses`, { visit_id: state.b.visitId });
  assert.equal(refused.status, 409);
  assert.equal(refused.body.error, "other_patient");
  assert.match(refused.body.detail, /Wanda Workflow/);
  // an explicit "it is theirs" enables the start; "Choose another file" goes back to the file step
  const confirm = warning.getByLabel(/It is Wanda Workflow's recording/);
  await confirm.check();
  assert.equal(await start.isEnabled(), true);
  await confirm.uncheck();
  assert.equal(await start.isDisabled(), true);
  await warning.getByRole("button", { name: "Choose another file" }).click();
  await page.getByRole("heading", { name: "2. Recording imported" }).waitFor({ state: "detached" });
  await page.getByRole("button", { name: "Upload", exact: true }).waitFor();
  const b = await (await page.request.get(`${app.baseUrl}/api/v1/visits/${state.b.visitId}/recordings`)).json();
  assert.deepEqual(b.items, [], "nothing filed for the other patient");
  assert.equal((await analysesOf(page, state.walkRecordingId)).length, 1, "no analysis queued");
  noConsoleErrors(ui.consoleErrors);
});

test("a patient's body size is edited and their visits are re-analysed with it", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/patients/${state.a.patient.id}`);
  await page.getByRole("heading", { level: 1, name: "Wanda Workflow" }).waitFor();
  await page.getByRole("button", { name: "Edit" }).click();
  await page.getByLabel("Height (m)").fill("1.85");
  await page.getByLabel("Diagnosis").fill("idiopathic Parkinson's disease, H&Y 2");
  await page.getByLabel("Date of birth").fill("1949-07-01");
  await ui.screenshot("workflow-edit-patient");
  await page.getByRole("button", { name: "Save changes" }).click();
  const profile = page.locator("section", { has: page.getByRole("heading", { name: "Profile" }) });
  await profile.getByText("1.85 m").waitFor();
  await profile.getByText("idiopathic Parkinson's disease, H&Y 2").waitFor();
  const stored = await (await page.request.get(`${app.baseUrl}/api/v1/patients/${state.a.patient.id}`)).json();
  assert.equal(stored.height_m, 1.85);
  assert.equal(stored.birth_date, "1949-07-01");
  await profile.getByRole("button", { name: "Re-analyse the visits" }).click();
  await profile.getByText("1 analysis queued with the new body size").waitFor();
  await ui.screenshot("workflow-reanalysed");
  const runs = await analysesOf(page, state.walkRecordingId);
  assert.equal(runs.length, 2);
  assert.equal(runs[0].parameters.body.height_m, 1.85, "the new analysis uses the new height");
  assert.equal(runs[1].parameters.body.height_m, 1.7, "the earlier one is kept");
  noConsoleErrors(ui.consoleErrors);
});

/** What Plotly drew in the chart `name`: x tick labels, and the legend's and x-axis title's boxes. */
function chartLayout(page, name) {
  return page.evaluate((chart) => {
    const g = document.querySelector(`.js-plotly-plot[data-chart='${chart}']`);
    const box = (el) => {
      if (!el) return null;
      const r = el.getBoundingClientRect();
      return { top: r.top, bottom: r.bottom, left: r.left, right: r.right };
    };
    return {
      ticks: [...g.querySelectorAll(".xtick text")].map((t) => t.textContent),
      legend: box(g.querySelector(".legend")),
      xtitle: box(g.querySelector(".g-xtitle text, .xtitle")),
      legendMarkers: [...g.querySelectorAll(".legend .traces path.scatterpts")].map((p) => `${p.getAttribute("d")} ${p.style.fill || p.style.stroke}`),
    };
  }, name);
}

const overlaps = (a, b) => a && b && a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

test("charts: one visit ticks in days; legends clear of the x-axis title; left, right and flagged steps told apart", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/patients/${state.a.patient.id}`);
  await chartsReady(page, 4);
  const trend = await chartLayout(page, "trend-step_length_m");
  assert.ok(trend.ticks.length >= 3, `date ticks: ${trend.ticks.join(", ")}`);
  for (const tick of trend.ticks) assert.match(tick, /^\d{2} [A-Z][a-z]{2}$/, `a day, not a time of day: ${tick}`);
  assert.ok(trend.ticks.includes("02 Mar"), "the visit's day is ticked");
  const session = (await analysesOf(page, state.walkRecordingId)).find((a) => a.status === "done");
  await page.goto(`${app.baseUrl}/analyses/${session.id}`);
  await chartsReady(page, 4);
  for (const name of ["tilt", "steps", "bias-acc"]) {
    const drawn = await chartLayout(page, name);
    assert.ok(drawn.legend, `${name}: a legend`);
    assert.ok(!overlaps(drawn.legend, drawn.xtitle), `${name}: the legend ${JSON.stringify(drawn.legend)} covers the x title ${JSON.stringify(drawn.xtitle)}`);
  }
  const steps = await chartLayout(page, "steps");
  assert.equal(new Set(steps.legendMarkers).size, steps.legendMarkers.length, `distinct legend markers: ${steps.legendMarkers.join(" | ")}`);
  assert.ok(steps.legendMarkers.length >= 2);
  await ui.screenshot("workflow-session-charts");
  noConsoleErrors(ui.consoleErrors);
});

test("the visit page exports the visit's FHIR Bundle and says why it cannot send to the EHR", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/visits/${state.a.visitId}`);
  const ehr = page.locator("section", { has: page.getByRole("heading", { name: "Electronic health record (FHIR)" }) });
  const saving = page.waitForEvent("download");
  await ehr.getByRole("button", { name: "Export this visit (FHIR)" }).click();
  const download = await saving;
  // a name a clinic can file: the MRN and the visit date (backend/gaitlab/downloads.py)
  assert.match(download.suggestedFilename(), /^fhir_FLOW-A-\d+_2026-03-02\.fhir\.json$/);
  const bundle = JSON.parse(readFileSync(await download.path(), "utf8"));
  assert.equal(bundle.resourceType, "Bundle");
  assert.ok(bundle.entry.some((e) => e.resource.resourceType === "Observation"), "the visit's results");
  await ehr.getByText(/^Saved fhir_FLOW-A-/).waitFor();
  // `gaitlab run` configures no EHR (GET /ehr/status): the push is disabled, with the reason under it
  const send = ehr.getByRole("button", { name: "Send the patient's results to the EHR" });
  await ehr.getByText(/^No EHR is connected to this GaitLab yet/).waitFor();
  assert.equal(await send.isDisabled(), true);
  noConsoleErrors(ui.consoleErrors);
});
