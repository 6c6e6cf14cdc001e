// Debian's chromium driven by playwright-core (no browser download). Console errors fail the test.
/* global document */
import assert from "node:assert/strict";
import { mkdirSync } from "node:fs";
import { join, resolve } from "node:path";
import { chromium } from "playwright-core";

export const artifacts = resolve(import.meta.dirname, "..", "..", "test-artifacts", "e2e");

/**
 * A new browser context with one page (`contextOptions`: viewport, hasTouch, storageState…, as Playwright's
 * `browser.newContext`), collecting the page's console errors.
 */
export async function newPage(browser, contextOptions = {}) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, ...contextOptions });
  const page = await context.newPage();
  const consoleErrors = [];
  page.on("console", (msg) => {
    if (msg.type() === "error") consoleErrors.push(msg.text());
  });
  page.on("pageerror", (err) => consoleErrors.push(String(err)));
  mkdirSync(artifacts, { recursive: true });
  return {
    context,
    page,
    consoleErrors,
    async screenshot(name) {
      await page.screenshot({ path: join(artifacts, `${name}.png`), fullPage: true });
    },
  };
}

export async function openBrowser(contextOptions = {}) {
  const executablePath = process.env.CHROMIUM_PATH ?? "/usr/bin/chromium";
  const browser = await chromium.launch({
    executablePath,
    headless: true,
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
  return { browser, ...(await newPage(browser, contextOptions)) };
}

/** Fails with the collected browser console errors, if any. */
export function noConsoleErrors(errors) {
  assert.deepEqual(errors, [], `browser console errors:\n${errors.join("\n")}`);
}

/** Waits until at least `count` charts are on the page and every one of them says it is drawn. */
export async function chartsReady(page, count, timeout = 30_000) {
  await page.waitForFunction(
    (n) => {
      const charts = [...document.querySelectorAll("[data-chart]")];
      return charts.length >= n && charts.every((c) => c.getAttribute("data-ready") === "true");
    },
    count,
    { timeout },
  );
}
