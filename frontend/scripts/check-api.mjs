#!/usr/bin/env node
// Fails when src/api/schema.d.ts is not what `npm run gen:api` would produce
// from openapi.json, so the typed client can never drift from the back end.
import { spawnSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const root = resolve(dirname(fileURLToPath(import.meta.url)), "..");
const schemaPath = join(root, "openapi.json");
const committedPath = join(root, "src/api/schema.d.ts");
const cli = join(root, "node_modules/openapi-typescript/bin/cli.js");

const tempDir = mkdtempSync(join(tmpdir(), "gaitlab-api-"));
const generatedPath = join(tempDir, "schema.d.ts");

/** @param {string} text */
const normalise = (text) => text.replace(/\r\n/g, "\n");

try {
  // Same CLI and arguments as the gen:api script, only the output differs.
  const result = spawnSync(process.execPath, [cli, schemaPath, "-o", generatedPath], {
    cwd: root,
    encoding: "utf8",
  });
  if (result.status !== 0) {
    process.stderr.write(result.stdout + result.stderr);
    console.error("check:api: openapi-typescript failed on openapi.json");
    process.exit(1);
  }

  let committed;
  try {
    committed = normalise(readFileSync(committedPath, "utf8"));
  } catch {
    console.error("check:api: src/api/schema.d.ts is missing. Run `npm run gen:api`.");
    process.exit(1);
  }
  const generated = normalise(readFileSync(generatedPath, "utf8"));

  if (committed !== generated) {
    const a = committed.split("\n");
    const b = generated.split("\n");
    const firstDiff = a.findIndex((line, i) => line !== b[i]);
    const line = firstDiff === -1 ? Math.min(a.length, b.length) : firstDiff;
    console.error("check:api: src/api/schema.d.ts is out of date with openapi.json.");
    console.error(`  first difference at line ${String(line + 1)}:`);
    console.error(`  - committed: ${a[line] ?? "<end of file>"}`);
    console.error(`  + generated: ${b[line] ?? "<end of file>"}`);
    console.error("Run `npm run gen:api` in frontend/ and commit the result.");
    process.exit(1);
  }
  console.log("check:api: src/api/schema.d.ts is up to date with openapi.json.");
} finally {
  rmSync(tempDir, { recursive: true, force: true });
}
