// axe-core in the e2e run: loaded into every page of a context (as an init script, so the app's
// Content-Security-Policy needs no exception), run on demand; serious and critical WCAG 2 A/AA violations fail.
import { createRequire } from "node:module";
/* global document, window */

const axePath = createRequire(import.meta.url).resolve("axe-core/axe.min.js");
const TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "wcag22aa"];

export async function withAxe(context) {
  await context.addInitScript({ path: axePath });
}

/**
 * Violations on the page as it is now: [{id, impact, help, nodes: [{target, summary}]}]; by default the serious
 * and critical ones of the WCAG 2 A/AA rules.
 */
export async function axeViolations(page, { tags = TAGS, impacts = ["serious", "critical"] } = {}) {
  return page.evaluate(async ([tags, impacts]) => {
    const results = await window.axe.run(document, { runOnly: { type: "tag", values: tags }, resultTypes: ["violations"] });
    return results.violations
      .filter((v) => impacts.includes(v.impact))
      .map((v) => ({
        id: v.id,
        impact: v.impact,
        help: v.help,
        nodes: v.nodes.map((n) => ({ target: n.target.join(" "), summary: n.failureSummary })),
      }));
  }, [tags, impacts]);
}

/** One line per violation and node, for an assertion message. */
export function describeViolations(byPage) {
  return Object.entries(byPage)
    .flatMap(([page, violations]) =>
      violations.flatMap((v) => v.nodes.map((n) => `${page}: [${v.impact}] ${v.id} (${v.help}) at ${n.target}: ${n.summary}`)),
    )
    .join("\n");
}
