#!/usr/bin/env node
// Prints the size of every built asset (raw and gzip) and fails when the
// main (entry) JS bundle exceeds the gzip budget.
//   BUNDLE_BUDGET_KB   budget for the entry JS chunk, gzip, in kB (default 400)
import { readdirSync, readFileSync, statSync } from "node:fs";
import { dirname, join, relative, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { gzipSync } from "node:zlib";

const root = resolve(dirname(fileURLToPath(import.meta.url)), "..");
const dist = join(root, "dist");
const budgetKb = Number(process.env["BUNDLE_BUDGET_KB"] ?? "400");

/** @param {number} bytes */
const kb = (bytes) => `${(bytes / 1000).toFixed(2)} kB`;

/** @param {string} dir @returns {string[]} */
function walk(dir) {
  return readdirSync(dir).flatMap((name) => {
    const path = join(dir, name);
    return statSync(path).isDirectory() ? walk(path) : [path];
  });
}

/** @type {Record<string, {file: string, isEntry?: boolean, css?: string[]}>} */
let manifest;
try {
  manifest = JSON.parse(readFileSync(join(dist, ".vite/manifest.json"), "utf8"));
} catch {
  console.error("size: dist/.vite/manifest.json not found. Run `npm run build` first.");
  process.exit(1);
}

const entries = Object.values(manifest).filter((chunk) => chunk.isEntry === true);
if (entries.length === 0) {
  console.error("size: no entry chunk in the Vite manifest.");
  process.exit(1);
}
const entryFiles = new Set(entries.map((chunk) => chunk.file));

const assets = walk(dist)
  .map((path) => relative(dist, path).split("\\").join("/"))
  .filter((file) => /\.(js|css)$/.test(file))
  .map((file) => {
    const content = readFileSync(join(dist, file));
    return { file, raw: content.length, gzip: gzipSync(content, { level: 9 }).length };
  })
  .sort((a, b) => b.gzip - a.gzip);

const width = Math.max(...assets.map((a) => a.file.length), 10);
console.log(`\nBundle sizes (budget for the main JS bundle: ${String(budgetKb)} kB gzip)`);
console.log(`  ${"file".padEnd(width)}  ${"raw".padStart(11)}  ${"gzip".padStart(11)}`);
for (const asset of assets) {
  const mark = entryFiles.has(asset.file)
    ? "  <- main"
    : /plotly/.test(asset.file)
      ? "  <- charts (plotly.js, loaded lazily)"
      : "";
  console.log(
    `  ${asset.file.padEnd(width)}  ${kb(asset.raw).padStart(11)}  ${kb(asset.gzip).padStart(11)}${mark}`,
  );
}
const totalJs = assets.filter((a) => a.file.endsWith(".js")).reduce((sum, a) => sum + a.gzip, 0);
console.log(`  total JS (gzip): ${kb(totalJs)}`);

let failed = false;
for (const file of entryFiles) {
  const asset = assets.find((a) => a.file === file);
  if (!asset) continue;
  if (asset.gzip > budgetKb * 1000) {
    console.error(`size: ${file} is ${kb(asset.gzip)} gzip, over the ${String(budgetKb)} kB budget.`);
    failed = true;
  }
}
if (failed) process.exit(1);
console.log(`size: main bundle within the ${String(budgetKb)} kB gzip budget.`);
