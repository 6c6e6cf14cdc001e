// End-to-end accessibility and tablet checks against the app as `make run` starts it (demo clinic seed):
// - sign-in and the upload wizard completed with the keyboard only, focus always visible;
// - axe-core on every main page: no serious or critical WCAG 2 A/AA violation; every chart has a name and a
//   text alternative;
// - at tablet sizes (768×1024 and 1024×768, touch): no horizontal page overflow, primary controls visible and
//   at least 40 px tall, charts inside their container (also after rotating the tablet).
/* global document, window */
import assert from "node:assert/strict";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { after, before, test } from "node:test";
import { axeViolations, describeViolations, withAxe } from "./axe.mjs";
import { chartsReady, newPage, noConsoleErrors, openBrowser } from "./browser.mjs";
import { simulatedCsv, startApp } from "./server.mjs";

const MIN_TARGET_PX = 40;
const TABLETS = [
  { name: "portrait", viewport: { width: 768, height: 1024 } },
  { name: "landscape", viewport: { width: 1024, height: 768 } },
];

let app;
let ui;
let tmp;
let csvPath;
const demo = {};
const violations = {};


/** Presses Tab until `target` has the focus (at most `max` times); the focus must be visible at every stop. */
async function tabTo(page, target, max = 80) {
  for (let i = 0; i < max; i++) {
    await page.keyboard.press("Tab");
    await assertFocusVisible(page);
    if (await target.evaluate((el) => el === document.activeElement).catch(() => false)) return;
  }
  assert.fail(`${String(target)} not reached with ${String(max)} Tab presses`);
}

/** The focused element draws a visible focus indicator (an outline of ≥ 2 px, or a box shadow). */
async function assertFocusVisible(page) {
  const focus = await page.evaluate(() => {
    const el = document.activeElement;
    if (el === document.body) return { what: "body", matches: true, outline: true, shadow: false };
    const style = window.getComputedStyle(el);
    return {
      what: `${el.tagName.toLowerCase()}${el.getAttribute("type") ? `[type=${el.getAttribute("type")}]` : ""}${el.id ? `#${el.id}` : ""} "${el.getAttribute("aria-label") ?? el.textContent?.trim().slice(0, 40) ?? ""}" (outline ${style.outlineStyle} ${style.outlineWidth}, :focus-visible ${String(el.matches(":focus-visible"))})`,
      // date/time inputs: the focus sits in their inner fields, the input draws the ring (index.css)
      matches: el.matches(":focus-visible") || el.matches(":is(input[type=date], input[type=time], input[type=datetime-local]):focus-within"),
      outline: style.outlineStyle !== "none" && parseFloat(style.outlineWidth) >= 2,
      shadow: style.boxShadow !== "none",
    };
  });
  assert.ok(focus.matches && (focus.outline || focus.shadow), `focus not visible on ${focus.what}`);
}

const advisories = {};

async function checkAxe(page, name) {
  violations[name] = await axeViolations(page);
  // for information (printed, not failed): the lesser WCAG findings and axe's best practices
  advisories[name] = await axeViolations(page, {
    tags: ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "wcag22aa", "best-practice"],
    impacts: ["minor", "moderate", "serious", "critical"],
  });
}

async function getJson(page, path) {
  const res = await page.request.get(app.baseUrl + path);
  assert.equal(res.status(), 200, `GET ${path}`);
  return res.json();
}

/** The demo clinic's first patient, its visit, recording and (finished) analysis. */
async function findDemo(page) {
  const patients = await getJson(page, "/api/v1/patients?limit=50");
  const patient = patients.items.find((p) => p.mrn === "DEMO-0001");
  assert.ok(patient, "demo patient seeded");
  const visits = await getJson(page, `/api/v1/patients/${patient.id}/visits`);
  const visit = visits.items[0];
  const recordings = await getJson(page, `/api/v1/visits/${visit.id}/recordings`);
  const recording = recordings.items[0];
  const deadline = Date.now() + 120_000;
  for (;;) {
    const analyses = await getJson(page, `/api/v1/recordings/${recording.id}/analyses`);
    const done = analyses.items.find((a) => a.status === "done");
    if (done) {
      Object.assign(demo, { patient, visit, recording, analysis: done });
      return;
    }
    assert.ok(Date.now() < deadline, "the demo analysis did not finish");
    await new Promise((r) => setTimeout(r, 500));
  }
}

before(async () => {
  tmp = mkdtempSync(join(tmpdir(), "gaitlab-e2e-a11y-"));
  csvPath = simulatedCsv(join(tmp, "keyboard-walk.csv"), 7);
  app = await startApp();
  assert.ok(app.demoLogin, "gaitlab run printed no demo login");
  ui = await openBrowser();
  await withAxe(ui.context);
});

after(async () => {
  await ui?.browser.close();
  await app?.stop();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

test("sign in with the keyboard only, focus visible", async () => {
  const { page } = ui;
  await page.goto(app.baseUrl + "/sign-in");
  await page.getByRole("heading", { level: 1, name: "Sign in" }).waitFor();
  // the audit itself works: an unnamed button added to the page is reported (then removed)
  await page.evaluate(() => document.querySelector("main").append(Object.assign(document.createElement("button"), { id: "axe-probe" })));
  const probe = await axeViolations(page);
  assert.ok(probe.some((v) => v.id === "button-name" && v.nodes.some((n) => n.target === "#axe-probe")), "axe reports a nameless button");
  await page.evaluate(() => document.getElementById("axe-probe").remove());
  await checkAxe(page, "sign-in");
  const email = page.getByLabel("E-mail");
  await tabTo(page, email, 15);
  await page.keyboard.type(app.demoLogin.email);
  await page.keyboard.press("Tab");
  assert.ok(await page.getByLabel("Password").evaluate((el) => el === document.activeElement), "Tab: e-mail → password");
  await assertFocusVisible(page);
  await page.keyboard.type(app.demoLogin.password);
  await tabTo(page, page.getByRole("button", { name: "Sign in" }), 3);
  await ui.screenshot("keyboard-sign-in");
  await page.keyboard.press("Enter");
  await page.getByRole("heading", { level: 1, name: "Patients" }).waitFor();
  await page.getByRole("button", { name: "Sign out" }).waitFor();
  await findDemo(page);
  noConsoleErrors(ui.consoleErrors);
});

/** Runs `steps`; on failure saves a screenshot and adds what had the focus to the error. */
async function diagnosed(name, steps) {
  try {
    await steps();
  } catch (err) {
    const focus = await ui.page
      .evaluate(() => `${document.activeElement?.tagName ?? "?"} "${document.activeElement?.textContent?.slice(0, 60) ?? ""}"`)
      .catch(() => "?");
    await ui.screenshot(`${name}-failed`).catch(() => undefined);
    err.message = `${err.message}\n(focus on ${focus} at ${ui.page.url()}; screenshot ${name}-failed.png)`;
    throw err;
  }
}

test("the upload wizard can be completed with the keyboard only", () => diagnosed("keyboard-upload", async () => {
  const { page } = ui;
  // Listen for the file chooser before it can open: Playwright turns the interception on asynchronously, and
  // a listener added just before the key press can miss the dialog.
  let chosen;
  const chooser = new Promise((resolve) => {
    chosen = resolve;
  });
  page.once("filechooser", (c) => chosen(c));
  await page.goto(`${app.baseUrl}/patients/${demo.patient.id}`);
  await page.getByRole("heading", { level: 1, name: demo.patient.name }).waitFor();
  await chartsReady(page, 4);
  // record a visit (the form's defaults: now, straight walk) → the wizard
  await tabTo(page, page.getByRole("button", { name: "Record visit and upload" }));
  await page.keyboard.press("Enter");
  await page.getByRole("heading", { name: "1. Recording files" }).waitFor();
  // the file input opens the file chooser from the keyboard (Space)
  await tabTo(page, page.getByLabel("Choose files or a zip"));
  await page.keyboard.press("Space");
  const dialog = await Promise.race([chooser, new Promise((r) => setTimeout(r, 15_000))]);
  assert.ok(dialog, "Space on the file input opens the file chooser");
  await dialog.setFiles(csvPath);
  // (a disabled button is skipped by Tab: wait until the wizard has taken the file, as the user sees it)
  await page.getByText(/^Selected: keyboard-walk\.csv/).waitFor();
  await tabTo(page, page.getByRole("button", { name: "Upload", exact: true }), 5);
  await page.keyboard.press("Enter");
  const imported = page.getByRole("heading", { name: "2. Recording imported" });
  await imported.waitFor({ timeout: 60_000 });
  // the Upload button is gone: the focus moves to the result instead of falling back to the page
  await page.waitForFunction(() => document.activeElement?.textContent === "2. Recording imported");
  await page.getByRole("heading", { name: "3. Sensors found — confirm their locations" }).waitFor();
  await checkAxe(page, "upload-sensors");
  // the configuration is chosen with the arrow keys, as radio buttons are
  const four = page.getByRole("radio", { name: /^4 sensors/ });
  await tabTo(page, four, 30);
  assert.equal(await four.isChecked(), true, "the recommended configuration is preselected");
  await page.keyboard.press("ArrowDown");
  const three = page.getByRole("radio", { name: /^3 sensors: both shanks and the left thigh/ });
  assert.equal(await three.isChecked(), true, "ArrowDown picks the next configuration");
  await page.keyboard.press("ArrowUp");
  assert.equal(await four.isChecked(), true);
  await ui.screenshot("keyboard-upload-sensors");
  await tabTo(page, page.getByRole("button", { name: "Start the analysis" }), 10);
  await page.keyboard.press("Enter");
  const open = page.getByRole("link", { name: "Open the session" });
  await open.waitFor({ timeout: 120_000 });
  await page.waitForFunction(() => document.activeElement?.textContent === "5. Analysis");
  await checkAxe(page, "upload-done");
  await tabTo(page, open, 5);
  await ui.screenshot("keyboard-upload-done");
  await page.keyboard.press("Enter");
  await page.getByRole("heading", { level: 1, name: /^Session · 4 sensors · improved estimator/ }).waitFor();
  await chartsReady(page, 4);
  // the tilt chart's time window moves with the keyboard (the range slider below the plot cannot), announced
  const windowRange = () =>
    page.evaluate(() => [...document.querySelector("[data-chart=tilt]")._fullLayout.xaxis.range].map(Number));
  const status = page.getByRole("group", { name: /Time window of the tilt chart/ }).getByRole("status");
  const before = await windowRange();
  const announced = await status.textContent();
  await tabTo(page, page.getByRole("button", { name: "Later ▶" }), 60);
  await page.keyboard.press("Enter");
  await page.waitForFunction((start) => {
    const range = document.querySelector("[data-chart=tilt]")._fullLayout.xaxis.range;
    return Number(range[0]) > start;
  }, before[0]);
  const after = await windowRange();
  assert.ok(Math.abs(after[1] - after[0] - (before[1] - before[0])) < 0.01, `window kept its width: ${before} → ${after}`);
  assert.notEqual(await status.textContent(), announced, "the new window is announced");
  assert.match(await status.textContent(), new RegExp(`^Showing ${after[0].toFixed(1)} to ${after[1].toFixed(1)} s`));
  await ui.screenshot("keyboard-tilt-window");
  noConsoleErrors(ui.consoleErrors);
}));

/** The main pages, each with what must be on it once it is ready, and its primary controls. */
function mainPages() {
  return [
    {
      name: "patients",
      path: "/patients",
      ready: (page) => page.getByRole("link", { name: demo.patient.name }).waitFor(),
      controls: (page) => [
        page.getByRole("link", { name: "New patient" }),
        page.getByLabel("Search by name or MRN"),
        page.getByRole("link", { name: demo.patient.name }),
      ],
    },
    {
      name: "patient",
      path: `/patients/${demo.patient.id}`,
      ready: (page) => chartsReady(page, 4),
      charts: 4,
      controls: (page) => [
        page.getByRole("link", { name: "Report" }),
        page.getByLabel("Walking test"),
        page.getByRole("button", { name: "Record visit and upload" }),
      ],
    },
    {
      name: "visit",
      path: `/visits/${demo.visit.id}`,
      ready: (page) => page.getByRole("heading", { name: demo.recording.filename }).waitFor(),
      controls: (page) => [page.getByRole("link", { name: "Upload a recording" })],
    },
    {
      name: "upload",
      path: `/visits/${demo.visit.id}/upload`,
      ready: (page) => page.getByRole("heading", { name: "1. Recording files" }).waitFor(),
      controls: (page) => [page.getByLabel("Choose files or a zip"), page.getByRole("button", { name: "Upload", exact: true })],
    },
    {
      name: "session",
      path: `/analyses/${demo.analysis.id}`,
      ready: async (page) => {
        await chartsReady(page, 4);
        await page.getByRole("button", { name: "Run 2 sensors · improved estimator" }).waitFor();
      },
      charts: 4,
      controls: (page) => [
        page.getByLabel("Segment", { exact: true }),
        page.getByRole("button", { name: "Run 2 sensors · improved estimator" }),
        page.getByLabel("Flagged steps only"),
      ],
    },
    {
      name: "report-patient",
      path: `/patients/${demo.patient.id}/report`,
      ready: async (page) => {
        await page.getByRole("heading", { name: "Your walking, visit by visit" }).waitFor();
        await chartsReady(page, 1);
      },
      charts: 1,
      controls: (page) => [page.getByLabel("For the clinician"), page.getByRole("button", { name: "Print" })],
    },
    {
      name: "report-clinician",
      path: `/patients/${demo.patient.id}/report`,
      ready: async (page) => {
        await page.getByRole("heading", { name: "Your walking, visit by visit" }).waitFor();
        await page.getByLabel("For the clinician").check();
        await page.getByRole("heading", { name: "Clinician report" }).waitFor();
        await chartsReady(page, 2);
      },
      charts: 2,
      controls: (page) => [page.getByLabel("For the patient"), page.getByRole("button", { name: "Print" })],
    },
    {
      name: "settings",
      path: "/settings",
      ready: (page) => page.getByRole("heading", { level: 1, name: "Clinic settings" }).waitFor(),
      controls: (page) => [page.getByRole("link", { name: "Settings" })],
    },
  ];
}

/** Every chart's drawing is one image named by what it shows and described by text (one entry per chart). */
async function chartAlternatives(page) {
  return page.evaluate(() =>
    [...document.querySelectorAll("[data-chart]")].map((plot) => {
      const images = plot.querySelectorAll("svg[role=img]");
      const el = images.length === 1 ? images[0] : plot;
      const described = (el.getAttribute("aria-describedby") ?? "")
        .split(" ")
        .filter(Boolean)
        .map((id) => document.getElementById(id)?.textContent?.trim() ?? "")
        .join(" ");
      return {
        chart: plot.getAttribute("data-chart"),
        role: el.getAttribute("role"),
        name: el.getAttribute("aria-label") ?? "",
        described,
        // the rest of Plotly's layers are hidden from assistive technology, its mode bar buttons are named
        unhidden: [...plot.querySelectorAll("svg.main-svg")].filter((svg) => svg !== el && svg.getAttribute("aria-hidden") !== "true").length,
        unnamedButtons: [...plot.querySelectorAll("button")].filter((b) => !b.getAttribute("aria-label")).length,
        cloud: plot.querySelectorAll("[data-title='Share chart...']").length,
      };
    }),
  );
}

test("the main pages have no serious or critical accessibility violation, and charts have text alternatives", async () => {
  const { page } = ui;
  for (const p of mainPages()) {
    await page.goto(app.baseUrl + p.path);
    await p.ready(page);
    await checkAxe(page, p.name);
    for (const chart of await chartAlternatives(page)) {
      assert.equal(chart.role, "img", `${p.name}/${chart.chart}: role img`);
      assert.ok(chart.name.length > 10, `${p.name}/${chart.chart}: aria-label says what the chart shows`);
      assert.ok(chart.described.length > 20, `${p.name}/${chart.chart}: described by a text alternative`);
      assert.equal(chart.unhidden, 0, `${p.name}/${chart.chart}: Plotly's other layers hidden`);
      assert.equal(chart.unnamedButtons, 0, `${p.name}/${chart.chart}: mode bar buttons named`);
      assert.equal(chart.cloud, 0, `${p.name}/${chart.chart}: no button uploads the chart to Plotly Cloud`);
    }
  }
  // the step chart's text alternative is the table of steps, which it points to
  await page.goto(`${app.baseUrl}/analyses/${demo.analysis.id}`);
  await chartsReady(page, 4);
  const steps = (await chartAlternatives(page)).find((c) => c.chart === "steps");
  assert.match(steps.described, /table of steps/i);
  const result = await getJson(page, `/api/v1/analyses/${demo.analysis.id}/result`);
  const table = page.getByRole("table", { name: `Step table: ${String(result.steps.length)} steps` });
  assert.equal(await table.locator("tbody tr").count(), result.steps.length);
  const found = describeViolations(violations);
  console.log(`axe: ${String(Object.keys(violations).length)} pages checked, serious/critical violations:\n${found || "none"}`);
  const advice = describeViolations(Object.fromEntries(Object.entries(advisories).map(([k, v]) => [k, v.filter((x) => x.impact === "minor" || x.impact === "moderate")])));
  console.log(`axe, for information: moderate/minor findings and best practices:\n${advice || "none"}`);
  assert.equal(found, "", "serious or critical accessibility violations");
  noConsoleErrors(ui.consoleErrors);
});

/** Layout problems at the current viewport: page overflow, small or hidden controls, charts wider than their box. */
async function layoutProblems(page, controls) {
  const problems = await page.evaluate((min) => {
    const out = [];
    const width = window.innerWidth;
    const scroll = document.scrollingElement.scrollWidth;
    if (scroll > width) out.push(`page scrolls sideways: ${String(scroll)} px content in ${String(width)} px`);
    const name = (el) =>
      `${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ""} "${(el.getAttribute("aria-label") ?? el.textContent ?? "").trim().slice(0, 40)}"`;
    // every button, form control and link outside the charts (radio/checkbox: its label); links inside a
    // sentence are exempt (WCAG 2.5.8's inline exception), links in tables, lists and toolbars are not
    for (const el of document.querySelectorAll("button, a[href], select, input, textarea")) {
      if (el.matches(".skip-link")) continue;
      // in a chart only Plotly's mode bar buttons are controls, finger-sized on touch screens
      if (el.closest(".js-plotly-plot") && !(el.matches(".modebar-btn") && window.matchMedia("(pointer: coarse)").matches)) continue;
      if (el.matches("a:not(.button)") && el.closest("p, dd, figcaption, caption")) continue;
      const target = el.matches("input[type=radio], input[type=checkbox]") ? (el.closest("label") ?? el) : el;
      const box = target.getBoundingClientRect();
      if (box.width === 0 && box.height === 0) continue; // not rendered (e.g. a visually hidden input)
      if (box.height < min) out.push(`${name(target)} is ${box.height.toFixed(0)} px tall`);
    }
    for (const plot of document.querySelectorAll(".js-plotly-plot")) {
      const figure = plot.closest("figure");
      const box = figure.parentElement.getBoundingClientRect();
      const svg = plot.querySelector(".main-svg").getBoundingClientRect();
      if (svg.left < box.left - 1 || svg.right > box.right + 1 || svg.right > width) {
        out.push(
          `chart ${plot.getAttribute("data-chart")} spans ${svg.left.toFixed(0)}–${svg.right.toFixed(0)} px, its container ${box.left.toFixed(0)}–${box.right.toFixed(0)} px`,
        );
      }
    }
    return out;
  }, MIN_TARGET_PX);
  for (const control of controls) {
    const box = await control.boundingBox();
    const label = String(control);
    if (!box || !(await control.isVisible())) {
      problems.push(`${label} is not visible`);
      continue;
    }
    const width = page.viewportSize().width;
    if (box.x < 0 || box.x + box.width > width) problems.push(`${label} is off the screen sideways`);
    const target = (await control.evaluate((el) => el.matches("input[type=radio], input[type=checkbox]")))
      ? await control.evaluate((el) => (el.closest("label") ?? el).getBoundingClientRect().height)
      : box.height;
    if (target < MIN_TARGET_PX) problems.push(`${label} is ${target.toFixed(0)} px tall`);
  }
  return problems;
}

for (const tablet of TABLETS) {
  test(`tablet ${tablet.name} (${String(tablet.viewport.width)}×${String(tablet.viewport.height)}, touch): no sideways scrolling, touch-sized controls, charts fit`, async () => {
    const t = await newPage(ui.browser, {
      viewport: tablet.viewport,
      hasTouch: true,
      isMobile: true,
      storageState: await ui.context.storageState(),
    });
    try {
      const problems = [];
      for (const p of mainPages()) {
        await t.page.goto(app.baseUrl + p.path);
        await p.ready(t.page).catch(async (err) => {
          await t.screenshot(`tablet-${tablet.name}-${p.name}-not-ready`);
          throw err;
        });
        for (const issue of await layoutProblems(t.page, p.controls(t.page))) problems.push(`${p.name}: ${issue}`);
        await t.screenshot(`tablet-${tablet.name}-${p.name}`);
      }
      // the wizard's sensor step: the same bytes again (a duplicate: the existing recording is shown)
      await t.page.goto(`${app.baseUrl}/visits/${demo.visit.id}/upload`);
      await t.page.getByLabel("Choose files or a zip").setInputFiles(csvPath);
      await t.page.getByRole("button", { name: "Upload", exact: true }).tap();
      await t.page.getByRole("heading", { name: "3. Sensors found — confirm their locations" }).waitFor({ timeout: 60_000 });
      // those bytes belong to the visit of the keyboard test: the wizard says so and links to it
      await t.page.getByText("These bytes were uploaded before, for another visit").waitFor();
      const sensorControls = [
        t.page.locator("select[id*='-loc-']").first(),
        t.page.locator("select[id*='-loc-']").last(),
        t.page.getByRole("radio", { name: /^2 sensors/ }),
      ];
      for (const issue of await layoutProblems(t.page, sensorControls)) problems.push(`upload-sensors: ${issue}`);
      await t.screenshot(`tablet-${tablet.name}-upload-sensors`);
      // turning the tablet: the session charts follow the new width
      await t.page.goto(`${app.baseUrl}/analyses/${demo.analysis.id}`);
      await chartsReady(t.page, 4);
      const turned = { width: tablet.viewport.height, height: tablet.viewport.width };
      await t.page.setViewportSize(turned);
      await t.page.waitForFunction(
        () =>
          [...document.querySelectorAll(".js-plotly-plot")].every(
            (p) => Math.abs(p.querySelector(".main-svg").getBoundingClientRect().width - p.getBoundingClientRect().width) < 2,
          ),
        undefined,
        { timeout: 5_000 },
      );
      for (const issue of await layoutProblems(t.page, [])) problems.push(`session turned: ${issue}`);
      await t.screenshot(`tablet-${tablet.name}-session-turned`);
      assert.deepEqual(problems, [], `layout problems at ${tablet.name}:\n${problems.join("\n")}`);
      noConsoleErrors(t.consoleErrors);
    } finally {
      await t.context.close();
    }
  });
}
