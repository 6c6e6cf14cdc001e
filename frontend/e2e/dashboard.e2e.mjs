// End-to-end: the clinic dashboard in a real browser against the app as `make run` starts it.
/* global document */
// sign in → create a patient → record a visit → upload a simulated recording through the wizard → wait for the
// analysis → session charts (traces and points checked) → patient page (time to usable) → report; import errors
// shown with the API's message (nothing stored, the next upload works); the 2/3/4-sensor and paper/default
// comparison on the session page.
import assert from "node:assert/strict";
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";
import { chartsReady, noConsoleErrors, openBrowser } from "./browser.mjs";
import { simulatedCsv, startApp } from "./server.mjs";

// Time budgets: measured by bench/browser.sh, which runs this file with GAITLAB_E2E_BUDGETS=1 and so enforces
// them; `make e2e` (CI) checks behaviour and prints the timings — a slow or busy machine is not a defect.
const PATIENT_BUDGET_MS = 1500;
const CHARTS_BUDGET_MS = 1000;
const ENFORCE_BUDGETS = process.env.GAITLAB_E2E_BUDGETS === "1";

function withinBudget(ms, budgetMs, what) {
  if (ENFORCE_BUDGETS) assert.ok(ms <= budgetMs, `${what} in ${ms} ms > ${budgetMs} ms`);
  else if (ms > budgetMs) console.log(`${what} in ${ms} ms, over its ${budgetMs} ms budget (bench/browser.sh enforces it)`);
}

let app;
let ui;
let tmp;
let csvPath;
const state = {};
const timings = {};


/** Traces of every Plotly graph on the page: [{chart, traces: [{name, n}]}]. */
function plots(page) {
  return page.evaluate(() =>
    [...document.querySelectorAll(".js-plotly-plot")].map((g) => ({
      chart: g.getAttribute("data-chart"),
      renderMs: Number(g.getAttribute("data-render-ms")),
      traces: g.data.map((t) => ({ name: t.name, n: t.x.length, ny: t.y.length })),
    })),
  );
}

/** Removes the browser's one "Failed to load resource … 422" line an expected API refusal logs. */
function expectRefusal(status) {
  const i = ui.consoleErrors.findIndex((e) => e.includes(`status of ${String(status)}`));
  assert.ok(i >= 0, `expected a ${String(status)} answer in the console, got:\n${ui.consoleErrors.join("\n")}`);
  ui.consoleErrors.splice(i, 1);
}

/** Bad copies of the good recording, each with the message the API gives for it. */
function badFiles() {
  const lines = readFileSync(csvPath, "utf8").split("\n");
  const header = lines[0].split(",");
  const row = lines[2].split(",");
  row[header.indexOf("acc_y_mps2")] = "abc";
  const textInNumber = join(tmp, "bad-walk.csv");
  writeFileSync(textInNumber, [lines[0], lines[1], row.join(","), ...lines.slice(3)].join("\n"));
  const wrongHeader = join(tmp, "wrong-header.csv");
  writeFileSync(wrongHeader, ["loc,time,ax", ...lines.slice(1, 50)].join("\n"));
  const empty = join(tmp, "empty.csv");
  writeFileSync(empty, "");
  return [
    { path: textInNumber, detail: "bad-walk.csv: line 3, column 'acc_y_mps2': 'abc' is not a number" },
    { path: wrongHeader, detail: /^wrong-header\.csv: line 1: unrecognised header 'loc,time,ax'; expected GaitLab canonical CSV/, mapping: true },
    { path: empty, detail: "empty.csv: the file is empty" },
  ];
}

before(async () => {
  tmp = mkdtempSync(join(tmpdir(), "gaitlab-e2e-csv-"));
  csvPath = simulatedCsv(join(tmp, "walk.csv"), 3);
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
});

after(async () => {
  console.log("e2e timings:", JSON.stringify(timings));
  await ui?.browser.close();
  await app?.stop();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

test("sign in with the demo login", async () => {
  const { page } = ui;
  await page.goto(app.baseUrl + "/sign-in");
  await page.getByLabel("E-mail").fill(app.demoLogin.email);
  await page.getByLabel("Password").fill(app.demoLogin.password);
  await ui.screenshot("sign-in");
  await page.getByRole("button", { name: "Sign in" }).click();
  await page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  await page.getByRole("button", { name: "Sign out" }).waitFor();
  await page.locator("tbody tr").first().waitFor({ timeout: 15_000 }); // the demo patients
  await ui.screenshot("patients");
  noConsoleErrors(ui.consoleErrors);
});

test("create a patient and record a visit", async () => {
  const { page } = ui;
  await page.getByRole("link", { name: "New patient" }).click();
  await page.getByLabel("Medical record number").fill(`E2E-${Date.now()}`);
  await page.getByLabel("Full name").fill("Erin Endtoend");
  await page.getByLabel("Height (m)").fill("1.75");
  await ui.screenshot("new-patient");
  await page.getByRole("button", { name: "Create patient" }).click();
  await page.getByRole("heading", { level: 1, name: "Erin Endtoend" }).waitFor();
  state.patientUrl = page.url();
  await page.getByRole("button", { name: "Record visit and upload" }).click();
  await page.getByRole("heading", { name: "1. Recording files" }).waitFor();
  noConsoleErrors(ui.consoleErrors);
});

test("a bad file is refused with the API's message, nothing is stored, and the user can pick another", async () => {
  const { page } = ui;
  const visitId = page.url().split("/visits/")[1].split("/")[0];
  state.visitId = visitId;
  const alert = page.getByRole("alert").filter({ hasText: "The recording could not be imported" });
  for (const [i, bad] of badFiles().entries()) {
    await page.getByLabel("Choose files or a zip").setInputFiles(bad.path);
    await assert.doesNotReject(alert.waitFor({ state: "detached", timeout: 5_000 }), "picking a file clears the error");
    await page.getByRole("button", { name: "Upload", exact: true }).click();
    await alert.waitFor({ timeout: 30_000 });
    const detail = await alert.locator(".error-message__detail").innerText();
    if (typeof bad.detail === "string") assert.equal(detail, bad.detail);
    else assert.match(detail, bad.detail);
    assert.match(await alert.innerText(), /Error code: import_error/);
    // columns it does not know: the way to read them (a column-mapping template in Settings) is offered
    const mapping = alert.getByRole("link", { name: "save a column-mapping template in Settings" });
    assert.equal(await mapping.count(), bad.mapping ? 1 : 0, `${bad.path}: column-mapping hint`);
    if (bad.mapping) assert.equal(await mapping.getAttribute("href"), "/settings");
    expectRefusal(422);
    if (i === 0) await ui.screenshot("upload-import-error");
    // the wizard stays on step 1, ready for another file
    assert.equal(await page.getByRole("heading", { name: "2. Recording imported" }).count(), 0);
    assert.equal(await page.getByRole("button", { name: "Upload", exact: true }).isEnabled(), true);
  }
  const res = await page.request.get(`${app.baseUrl}/api/v1/visits/${visitId}/recordings`);
  assert.equal(res.status(), 200);
  assert.deepEqual((await res.json()).items, [], "no recording stored for the visit");
  // ...and the visit page says so too, in a second tab (the wizard keeps its state for the next upload)
  const visitPage = await page.context().newPage();
  await visitPage.goto(`${app.baseUrl}/visits/${visitId}`);
  await visitPage.getByText("No recording uploaded yet.").waitFor();
  await visitPage.close();
  noConsoleErrors(ui.consoleErrors);
});

test("upload a simulated recording through the wizard and wait for the analysis", async () => {
  const { page } = ui;
  // the same wizard that refused the bad files: the error goes away and this upload goes through
  await page.getByLabel("Choose files or a zip").setInputFiles(csvPath);
  await page.getByRole("alert").filter({ hasText: "could not be imported" }).waitFor({ state: "detached" });
  const started = performance.now();
  await page.getByRole("button", { name: "Upload", exact: true }).click();
  await page.getByRole("heading", { name: "3. Sensors found — confirm their locations" }).waitFor({ timeout: 60_000 });
  timings.uploadMs = Math.round(performance.now() - started);
  const selects = page.locator("select[id*='-loc-']");
  assert.equal(await selects.count(), 4, "four sensors found");
  // the four leg sensors are proposed at their locations; 4 sensors is recommended
  const recommended = page.locator("label.choice", { hasText: "recommended" });
  assert.match(await recommended.innerText(), /4 sensors/);
  assert.equal(await page.locator("input[type=radio][name$='-config']").count(), 4, "configurations 4, 3 (×2), 2");
  await ui.screenshot("upload-sensors");
  const analysing = performance.now();
  await page.getByRole("button", { name: "Start the analysis" }).click();
  await page.getByRole("link", { name: "Open the session" }).waitFor({ timeout: 120_000 });
  timings.analysisMs = Math.round(performance.now() - analysing);
  await ui.screenshot("upload-done");
  noConsoleErrors(ui.consoleErrors);
});

test("the session page draws the tilt, bias and step charts with the document's data", async () => {
  const { page } = ui;
  const started = performance.now();
  await page.getByRole("link", { name: "Open the session" }).click();
  await chartsReady(page, 4);
  timings.sessionChartsMs = Math.round(performance.now() - started);
  state.sessionUrl = page.url();
  const analysisId = state.sessionUrl.split("/analyses/")[1];
  const res = await page.request.get(`${app.baseUrl}/api/v1/analyses/${analysisId}/result`);
  assert.equal(res.status(), 200);
  const doc = await res.json();
  state.doc = doc;
  const segments = Object.keys(doc.traces.segments);
  const n = doc.traces.time_s.length;
  const graphs = await plots(page);
  const tilt = graphs.find((g) => g.chart === "tilt");
  assert.ok(tilt, "tilt chart drawn");
  assert.equal(tilt.traces.length, segments.length + 2, "one trace per segment + heel strikes left/right");
  for (const t of tilt.traces.slice(0, segments.length)) assert.equal(t.n, n, `${t.name}: ${n} samples`);
  const strikes = tilt.traces.slice(segments.length);
  assert.equal(strikes[0].n, doc.traces.heel_strikes_s.left.length);
  assert.equal(strikes[1].n, doc.traces.heel_strikes_s.right.length);
  // left and right steps in the means, and the flagged ones (one marker style per trace: a legible legend)
  const steps = graphs.find((g) => g.chart === "steps");
  assert.deepEqual(steps.traces.map((t) => t.name).slice(0, 2), ["left steps", "right steps"]);
  assert.ok(steps.traces.length <= 3);
  assert.equal(steps.traces.reduce((n, t) => n + t.n, 0), doc.steps.length, "every step drawn once");
  const acc = graphs.find((g) => g.chart === "bias-acc");
  assert.deepEqual(acc.traces.map((t) => t.n), [n, n]);
  const gyr = graphs.find((g) => g.chart === "bias-gyr");
  assert.deepEqual(gyr.traces.map((t) => t.n), [n]);
  assert.equal(await page.locator("table.table--compact tbody tr").first().isVisible(), true);
  assert.ok(doc.steps.length > 5, "steps detected");
  await ui.screenshot("session");
  noConsoleErrors(ui.consoleErrors);
});

test("a 10-minute session's charts are drawn with every sample (time: bench/browser.sh)", async () => {
  const { page } = ui;
  // The same document stretched to 10 minutes (20 Hz traces, the steps repeated), served for this page.
  const doc = structuredClone(state.doc);
  const t = doc.traces.time_s;
  const dt = t.length > 1 ? t[1] - t[0] : 0.05;
  const n = Math.round(600 / dt);
  const tile = (arr) => Array.from({ length: n }, (_, i) => arr[i % arr.length]);
  doc.traces.time_s = Array.from({ length: n }, (_, i) => Math.round(i * dt * 1000) / 1000);
  for (const seg of Object.values(doc.traces.segments)) {
    seg.tilt_deg = tile(seg.tilt_deg);
    for (const k of Object.keys(seg.bias)) seg.bias[k] = tile(seg.bias[k]);
  }
  const span = t[t.length - 1] + dt;
  const reps = Math.ceil(600 / span);
  for (const side of ["left", "right"]) {
    const hs = doc.traces.heel_strikes_s[side];
    doc.traces.heel_strikes_s[side] = Array.from({ length: reps }, (_, r) => hs.map((h) => h + r * span)).flat();
  }
  doc.steps = Array.from({ length: reps }, (_, r) =>
    state.doc.steps.map((s) => ({ ...s, heel_strike_s: s.heel_strike_s + r * span })),
  )
    .flat()
    .map((s, i) => ({ ...s, index: i }));
  const body = JSON.stringify(doc);
  await page.route("**/api/v1/analyses/*/result", (route) =>
    route.fulfill({ status: 200, contentType: "application/json", body }),
  );
  const navigated = performance.now();
  await page.goto(state.sessionUrl);
  await chartsReady(page, 4);
  timings.tenMinuteNavigationToChartsMs = Math.round(performance.now() - navigated);
  const graphs = await plots(page);
  await page.unroute("**/api/v1/analyses/*/result");
  const tilt = graphs.find((g) => g.chart === "tilt");
  assert.equal(tilt.traces[0].n, n, "10 minutes of tilt samples");
  timings.tenMinuteSamplesPerTrace = n;
  timings.tenMinuteSteps = doc.steps.length;
  // Draw time of the charts: from the moment the data reached them to Plotly having drawn them (data-render-ms).
  timings.tenMinuteChartsDrawnMs = Math.max(...graphs.map((g) => g.renderMs));
  timings.tenMinuteChartRenderMs = Object.fromEntries(graphs.map((g) => [g.chart, g.renderMs]));
  await ui.screenshot("session-10-minutes");
  console.log(
    `10-minute session: charts drawn in ${timings.tenMinuteChartsDrawnMs} ms; ` +
      `navigation to drawn charts ${timings.tenMinuteNavigationToChartsMs} ms`,
  );
  withinBudget(timings.tenMinuteChartsDrawnMs, CHARTS_BUDGET_MS, "10-minute charts drawn");
  noConsoleErrors(ui.consoleErrors);
});

test("the patient page is usable and its trend charts open the session (time: bench/browser.sh)", async () => {
  const { page } = ui;
  const started = performance.now();
  await page.goto(state.patientUrl);
  await page.getByRole("heading", { level: 1, name: "Erin Endtoend" }).waitFor();
  await chartsReady(page, 4);
  timings.patientPageUsableMs = Math.round(performance.now() - started);
  console.log(`patient page usable after ${timings.patientPageUsableMs} ms`);
  const graphs = await plots(page);
  const step = graphs.find((g) => g.chart === "trend-step_length_m");
  assert.ok(step, "step length trend drawn");
  assert.equal(step.traces.length, 1, "one configuration");
  assert.equal(step.traces[0].n, 1, "one visit");
  await ui.screenshot("patient");
  withinBudget(timings.patientPageUsableMs, PATIENT_BUDGET_MS, "patient page usable");
  noConsoleErrors(ui.consoleErrors);
});

test("the report opens in both versions", async () => {
  const { page } = ui;
  await page.getByRole("link", { name: "Report" }).click();
  await page.getByRole("heading", { name: "Your walking, visit by visit" }).waitFor();
  await page.getByText(/Your steps were on average \d+ cm long/).waitFor();
  await ui.screenshot("report-patient");
  await page.getByLabel("For the clinician").check();
  await page.getByRole("heading", { name: "Clinician report" }).waitFor();
  await chartsReady(page, 1);
  await ui.screenshot("report-clinician");
  await page.goto(app.baseUrl + "/settings");
  await page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor();
  await ui.screenshot("settings");
  noConsoleErrors(ui.consoleErrors);
});

/** Step lengths drawn in the step chart, per side (kept and flagged together, by time), as the page holds them. */
function drawnSteps(page) {
  return page.evaluate(() => {
    const g = document.querySelector(".js-plotly-plot[data-chart='steps']");
    return ["left", "right"].map((side) => {
      const points = g.data.flatMap((t) => [...t.x].map((x, i) => ({ x, y: t.y[i], side: t.customdata[i] })));
      const mine = points.filter((p) => p.side === side).sort((a, b) => a.x - b.x);
      return { name: `${side} steps`, x: mine.map((p) => p.x), y: mine.map((p) => p.y) };
    });
  });
}

function expectedSteps(doc) {
  return ["left", "right"].map((side) => {
    const mine = doc.steps.filter((s) => s.side === side);
    return { name: `${side} steps`, x: mine.map((s) => s.heel_strike_s), y: mine.map((s) => s.length_m) };
  });
}

const fmt3 = (v) => (v === null || v === undefined ? "–" : v.toFixed(3)); // as the page's fmt(value, 3)
// the methods by their clinician names, as src/lib/methods.ts shows them
const METHOD_NAMES = { best: "improved estimator", paper: "paper's method" };
const configName = (a) =>
  `${String(a.sensors)} sensors${a.thigh ? ` (${a.thigh} thigh)` : ""} · ${METHOD_NAMES[a.method] ?? a.method}`;

test("the session page compares 2, 3 and 4 sensors and the paper's method on the same recording", async () => {
  const { page } = ui;
  await page.goto(state.sessionUrl);
  await chartsReady(page, 4);
  const compare = page.locator("section", { has: page.getByRole("heading", { name: "Compare configurations and methods" }) });
  await compare.getByRole("button", { name: "Run 2 sensors · improved estimator" }).waitFor();
  // the shown analysis is marked, the others can be run
  assert.equal(await compare.locator("[aria-current='true']").count(), 1);
  const others = [
    { sensors: 2, thigh: null, method: "best" },
    { sensors: 3, thigh: "left", method: "best" },
    { sensors: 4, thigh: null, method: "paper" },
  ].map(configName);
  for (const name of others) {
    await compare.getByRole("button", { name: `Run ${name}` }).click();
    await compare.getByRole("button", { name: `Show ${name}` }).waitFor({ timeout: 120_000 });
  }
  // the side-by-side table holds the comparison endpoint's values, one column per configuration
  const recordingId = state.doc.analysis.recording_id;
  const res = await page.request.get(`${app.baseUrl}/api/v1/recordings/${recordingId}/comparison`);
  assert.equal(res.status(), 200);
  const comparison = await res.json();
  assert.equal(comparison.analyses.length, 4, "4 configurations compared");
  const table = compare.locator("table", { has: page.locator("caption", { hasText: "Side by side" }) });
  await table.waitFor();
  const headers = await table.locator("thead th").allInnerTexts();
  assert.deepEqual(headers, ["Metric", ...comparison.analyses.map(configName), "Spread (max − min)"]);
  assert.deepEqual(
    comparison.analyses.map(configName).sort(),
    ["4 sensors · improved estimator", ...others].sort(),
    "the comparison holds the four configurations",
  );
  const stepRow = comparison.rows.find((r) => r.metric === "step_length_m");
  const cells = await table.locator("tbody tr", { has: page.getByRole("rowheader", { name: "Step length (m)", exact: true }) }).locator("td").allInnerTexts();
  assert.deepEqual(cells, [...comparison.analyses.map((a) => fmt3(stepRow.values[a.id])), fmt3(stepRow.spread)]);
  await ui.screenshot("session-compare");

  // toggling to another configuration shows that analysis' data: its segments, its steps, its mean
  const drawn = {};
  for (const name of others) {
    const target = comparison.analyses.find((a) => configName(a) === name);
    await compare.getByRole("button", { name: `Show ${name}` }).click();
    await page.getByRole("heading", { level: 1, name: `Session · ${name}` }).waitFor();
    assert.ok(page.url().endsWith(`/analyses/${target.id}`));
    await chartsReady(page, 4);
    const doc = await (await page.request.get(`${app.baseUrl}/api/v1/analyses/${target.id}/result`)).json();
    const graphs = await plots(page);
    const tilt = graphs.find((g) => g.chart === "tilt");
    const segments = Object.keys(doc.traces.segments);
    assert.equal(tilt.traces.length, segments.length + 2, `${name}: one tilt trace per segment + heel strikes`);
    if (target.sensors === 2) assert.deepEqual(segments.sort(), ["left_shank", "right_shank"]);
    if (target.sensors === 3) {
      assert.ok(tilt.traces.some((t) => t.name === "right thigh (predicted)"), "3 sensors: the right thigh is predicted");
    }
    const steps = await drawnSteps(page);
    assert.deepEqual(steps, expectedSteps(doc), `${name}: the step chart holds this analysis' steps`);
    drawn[name] = steps;
    const card = page.locator(".metric-card", { hasText: "Step length" }).first().locator(".metric-card__value");
    const mean = stepRow.values[target.id];
    const value = await card.innerText();
    if (mean === null) assert.equal(value, "–", `${name}: no mean step length`);
    else assert.ok(value.startsWith(`${fmt3(mean)} ± `), `${name}: mean step length ${value} is the comparison's ${fmt3(mean)}`);
    const rows = await page.locator("table.table--compact", { has: page.locator("caption", { hasText: "Step table" }) }).locator("tbody tr").count();
    assert.equal(rows, doc.steps.length, `${name}: one table row per step`);
    await ui.screenshot(`session-${String(target.sensors)}${target.thigh ? `-${target.thigh}` : ""}-${target.method}`);
  }
  // the configurations really differ (otherwise the checks above could not tell them apart)
  const four = expectedSteps(state.doc);
  assert.notDeepEqual(drawn["2 sensors · improved estimator"], four);
  assert.notDeepEqual(drawn["4 sensors · paper's method"], four);
  noConsoleErrors(ui.consoleErrors);
});
