// End-to-end: numbers a clinic can act on (issue 23 items 5–8, 11), against the app as `make run` starts it.
// One patient, four visits: medication OFF, ON, OFF (real HuGaDB walks from ../shared/data when they are
// there) and OFF again with a short simulated walk (8 steps in the means: below the clinic's minimum of 10).
// The first visit is also re-analysed with the paper's method and with 2 sensors (comparison runs). HuGaDB 01_00
// swaps its left and right step lengths half-way (0.53 / 0.77 m, then 0.92 / 0.53 m).
/* global document */
import assert from "node:assert/strict";
import { existsSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { after, before, test } from "node:test";
import { axeViolations, describeViolations, withAxe } from "./axe.mjs";
import { chartsReady, noConsoleErrors, openBrowser } from "./browser.mjs";
import { simulatedCsv, startApp } from "./server.mjs";
import { signIn } from "./sign-in.mjs";

const HUGADB = resolve(import.meta.dirname, "..", "..", "..", "shared", "data", "hugadb");
const REAL = ["01_00", "06_00", "08_02-Test"].map((n) => join(HUGADB, `HuGaDB_v1_walking_${n}.txt`));
const HAVE_REAL = REAL.every((p) => existsSync(p));
const NO_REAL = HAVE_REAL ? false : `real recordings not available: ${HUGADB} (the swap needs HuGaDB 01_00)`;

let app;
let ui;
let tmp;
const state = { visits: [] };

async function csrf(page) {
  const cookie = (await page.context().cookies()).find((c) => c.name === "gaitlab_csrf");
  return { "X-CSRF-Token": cookie?.value ?? "" };
}

async function post(page, path, data) {
  const res = await page.request.post(app.baseUrl + path, { data, headers: await csrf(page) });
  assert.ok(res.ok(), `POST ${path}: ${res.status()} ${await res.text()}`);
  return res.json();
}

async function getJson(page, path) {
  const res = await page.request.get(app.baseUrl + path);
  assert.ok(res.ok(), `GET ${path}: ${res.status()}`);
  return res.json();
}

async function upload(page, visitId, path) {
  const name = path.split("/").pop();
  const res = await page.request.post(
    `${app.baseUrl}/api/v1/visits/${visitId}/recordings?filename=${encodeURIComponent(name)}&analyze=true`,
    { data: readFileSync(path), headers: { ...(await csrf(page)), "Content-Type": "application/octet-stream" } },
  );
  assert.ok([200, 201].includes(res.status()), `upload ${name}: ${res.status()} ${await res.text()}`);
  return res.json();
}

/** Every analysis of the patient's recordings, once none is queued or running. */
async function settled(page, recordingIds, timeout = 240_000) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const all = (await Promise.all(recordingIds.map((id) => getJson(page, `/api/v1/recordings/${id}/analyses`)))).flatMap((r) => r.items);
    if (all.every((a) => a.status === "done" || a.status === "failed")) return all;
    assert.ok(Date.now() < deadline, `analyses still running: ${all.map((a) => a.status).join(", ")}`);
    await new Promise((r) => setTimeout(r, 1000));
  }
}

async function legendOf(page, chart) {
  return page.evaluate((name) => {
    const g = document.querySelector(`.js-plotly-plot[data-chart='${name}']`);
    return [...g.querySelectorAll(".legend .legendtext")].map((t) => t.textContent);
  }, chart);
}

before(async () => {
  tmp = mkdtempSync(join(tmpdir(), "gaitlab-e2e-trends-"));
  const short = simulatedCsv(join(tmp, "short-walk.csv"), 5);
  const walks = HAVE_REAL ? REAL : [simulatedCsv(join(tmp, "a.csv"), 6), simulatedCsv(join(tmp, "b.csv"), 7), simulatedCsv(join(tmp, "c.csv"), 8)];
  if (!HAVE_REAL) console.log(NO_REAL);
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
  await withAxe(ui.context);
  const { page } = ui;
  await signIn(page, app.baseUrl, app.demoLogin);
  await page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  const patient = await post(page, "/api/v1/patients", { mrn: `TREND-${Date.now()}`, name: "Tess Trend", height_m: 1.75 });
  state.patientId = patient.id;
  const plan = [
    ["2026-01-10T10:00:00+00:00", "medication OFF", walks[0]],
    ["2026-02-10T10:00:00+00:00", "medication ON", walks[1]],
    ["2026-03-10T10:00:00+00:00", "medication OFF", walks[2]],
    ["2026-04-10T10:00:00+00:00", "medication OFF", short],
  ];
  for (const [when, condition, file] of plan) {
    const visit = await post(page, `/api/v1/patients/${patient.id}/visits`, { visit_at: when, condition });
    const up = await upload(page, visit.id, file);
    state.visits.push({ id: visit.id, when, condition, recordingId: up.recording.id, analysisId: up.analysis.id });
  }
  await settled(page, state.visits.map((v) => v.recordingId));
  const first = state.visits[0];
  state.paper = (await post(page, `/api/v1/analyses/${first.analysisId}/reanalyze`, { method: "paper" })).id;
  state.two = (await post(page, `/api/v1/analyses/${first.analysisId}/reanalyze`, { sensors: 2 })).id;
  const all = await settled(page, state.visits.map((v) => v.recordingId));
  assert.ok(all.every((a) => a.status === "done"), `every analysis done: ${all.map((a) => `${a.method} ${a.status} ${a.error ?? ""}`).join("; ")}`);
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

test("trends: the clinic's configuration only, conditions apart, an unreliable visit set apart, data quality said", async () => {
  const { page } = ui;
  const trends = await getJson(page, `/api/v1/patients/${state.patientId}/trends`);
  assert.deepEqual(
    trends.analyses.map((a) => a.analysis_id),
    state.visits.map((v) => v.analysisId),
    "one analysis per visit: the 4-sensor default ones; the paper and 2-sensor runs stay on the comparison panel",
  );
  await page.goto(`${app.baseUrl}/patients/${state.patientId}`);
  await chartsReady(page, 4);
  await page.getByTestId("trends-shown").getByText("Showing the most sensors of each visit, default method").waitFor();
  const legend = await legendOf(page, "trend-step_length_m");
  assert.deepEqual(legend, [
    "medication OFF · straight walk",
    "medication OFF · straight walk — unreliable (too few steps)",
    "medication ON · straight walk",
  ]);
  const quality = page.getByTestId("trend-quality");
  await quality.getByText(/8 of 10 steps used .* — unreliable: fewer than 10 steps, not compared/).waitFor();
  const analyses = trends.analyses.slice(0, 3);
  for (const a of analyses.filter((x) => x.warnings.length > 0 || x.sides_swapped)) {
    await quality.getByText(new RegExp(`${a.n_steps_used} of ${a.n_steps_found} steps used`)).first().waitFor();
  }
  const violations = await axeViolations(page);
  assert.equal(violations.length, 0, describeViolations({ trends: violations }));
  await ui.screenshot("trends-quality");
  noConsoleErrors(ui.consoleErrors);
});

test("report: like with like, a change judged against its uncertainty, the server's tables in both reports", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/patients/${state.patientId}/report`);
  const plain = page.getByTestId("plain-sentences");
  // The latest visit rests on 8 steps: said in plain words, not compared.
  await plain.getByText(/Too few steps could be measured at that visit .* This is based on 8 of your 10 steps/).first().waitFor();
  await page.getByRole("radio", { name: "For the clinician" }).check();
  const results = page.getByTestId("report-results");
  await results.waitFor();
  const rows = await results.locator("tbody tr").evaluateAll((trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  assert.equal(rows.length, 4);
  for (const cells of rows) {
    assert.match(cells[3], /^\d+ of \d+/, `steps used of found: ${cells[3]}`);
    assert.equal(cells[2], "straight walk");
    assert.match(cells[7], /^(\d+|–)$/, `cadence rounded to a step/min: ${cells[7]}`);
    assert.match(cells[4], /^(\d\.\d\d ± \d\.\d\d|–)$/, `step length to the cm with its margin: ${cells[4]}`);
  }
  assert.match(rows[3].at(-1), /unreliable: fewer than 10 steps/);
  const page_ = await page.content();
  assert.ok(!page_.includes("straight_walk") && !page_.includes("4 sensors · best"), "no internal labels");
  // Changes: only OFF → OFF (the 10 March visit against the 10 January one); the ON visit is compared with nothing.
  const changes = await page.getByTestId("report-changes").locator("tbody tr").evaluateAll((trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  assert.ok(changes.length >= 1);
  for (const cells of changes) {
    assert.equal(cells[2], "medication OFF · straight walk");
    assert.equal(cells[3], "2026-01-10");
    assert.match(cells[4], /^[+-]\d\.\d\d ± \d\.\d\d /, `a change with its margin: ${cells[4]}`);
    assert.ok(
      ["a real change", "below the clinically important difference", "may be measurement noise: within the margin of the change"].includes(cells[6]),
      cells[6],
    );
  }
  // Data-quality warnings: grouped across sensors (one line for the saturated channels), in both reports.
  const quality = await page.getByTestId("report-quality").locator("tbody tr").evaluateAll((trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  assert.ok(quality.length >= 1);
  if (HAVE_REAL) assert.ok(quality.some(([, note]) => /^\d+ sensors: the accelerometer reached its limit \(±/.test(note)), quality.join("\n"));
  assert.match(rows[0].at(-1), /data-quality notes? \(below\)/);
  // The server-rendered report carries the same tables.
  const html = await (await page.request.get(`${app.baseUrl}/api/v1/patients/${state.patientId}/report.html`)).text();
  for (const cells of rows) for (const cell of cells.slice(0, 9)) assert.ok(html.includes(cell.replaceAll("&", "&amp;")), `server report lacks ${cell}`);
  for (const cells of changes) assert.ok(html.includes(cells[6]));
  for (const [, note] of quality) assert.ok(html.includes(note.replaceAll("&", "&amp;").replaceAll("'", "&#x27;")), `server report lacks ${note}`);
  const violations = await axeViolations(page);
  assert.equal(violations.length, 0, describeViolations({ report: violations }));
  await ui.screenshot("trends-report-clinician");
  noConsoleErrors(ui.consoleErrors);
});

test("the paper's method is named the published reference, with its distance from the default", async () => {
  const { page } = ui;
  await page.goto(`${app.baseUrl}/analyses/${state.paper}`);
  const note = page.getByTestId("paper-note");
  await note.waitFor({ timeout: 30_000 });
  assert.match(
    await note.textContent(),
    /published reference method .*: on this recording its step length is \d\.\d\d m, \d\.\d\d m (shorter|longer) than the improved estimator's \d\.\d\d m/,
  );
  noConsoleErrors(ui.consoleErrors);
});

test("a left/right swap inside a recording is said, not summarised as symmetry", { skip: NO_REAL }, async () => {
  const { page } = ui;
  const [swapped] = (await getJson(page, `/api/v1/patients/${state.patientId}/trends`)).analyses;
  assert.equal(swapped.sides_swapped, true, "HuGaDB 01_00 is flagged");
  await page.goto(`${app.baseUrl}/analyses/${state.visits[0].analysisId}`);
  const cards = page.getByRole("list", { name: "Session metrics" });
  await cards.getByText("left/right swap").waitFor({ timeout: 30_000 });
  await page.getByText(/left and right step lengths swap at \d+ s \(left 0\.\d\d \/ right 0\.\d\d m before/).waitFor();
  await page.goto(`${app.baseUrl}/patients/${state.patientId}/report`);
  await page.getByRole("radio", { name: "For the clinician" }).check();
  const first = page.getByTestId("report-results").locator("tbody tr").first();
  assert.deepEqual(await first.locator("td").evaluateAll((tds) => [tds[5].textContent, tds[6].textContent]), ["swapped", "–"]);
  // FHIR: the panel says why, and the per-side values and asymmetry are not exported.
  const bundle = await getJson(page, `/api/v1/visits/${state.visits[0].id}/fhir`);
  const observations = bundle.entry.map((e) => e.resource).filter((r) => r.resourceType === "Observation");
  const codes = observations.flatMap((o) => o.code.coding.map((c) => c.code));
  assert.ok(codes.includes("step-length") && !codes.includes("step-length-asymmetry") && !codes.includes("step-length-left"));
  const notes = observations.find((o) => o.hasMember).note.map((n) => n.text);
  assert.match(notes[0], /^\d+ of \d+ steps used in the means/);
  assert.ok(notes.some((n) => n.includes("exchange their step lengths")));
  noConsoleErrors(ui.consoleErrors);
});

test("FHIR: every panel says how many steps its means rest on, and an unreliable visit says so", async () => {
  const { page } = ui;
  const bundle = await getJson(page, `/api/v1/patients/${state.patientId}/fhir`);
  const panels = bundle.entry.map((e) => e.resource).filter((r) => r.resourceType === "Observation" && r.component);
  assert.equal(panels.length, 4, "one panel per visit: the chosen analysis only");
  for (const panel of panels) assert.match(panel.note[0].text, /^\d+ of \d+ steps used in the means/);
  const last = panels.find((p) => p.effectiveDateTime.startsWith("2026-04-10"));
  assert.ok(last.note.some((n) => n.text.startsWith("unreliable: fewer than 10 steps")));
});
