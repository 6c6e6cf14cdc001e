import type { PlotData } from "plotly.js-dist-min";

/**
 * Plotly renders a subset of HTML in every text it draws — trace names (legend), `text`, `hovertext`, titles —
 * including `<a href>` links and styled `<span>`s. Text that comes from users (a visit's condition, a name) is
 * escaped so that it is shown, never interpreted: `<a href="…">` reads as itself. Plotly decodes `&lt;`,
 * `&gt;` and `&amp;` back for display. (The report's server-side charts do the same: gaitlab.reports.charts.)
 */
export function plotlyText(text: string): string {
  return text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

/** {@link plotlyText}, but line breaks (`<br>`, which hover texts use) stay line breaks: harmless markup. */
export function plotlyLines(text: string): string {
  return plotlyText(text).replace(/&lt;br\s*\/?&gt;/gi, "<br>");
}

type Texts = string | readonly unknown[] | undefined;

function escapeTexts<T extends Texts>(value: T): T {
  if (typeof value === "string") return plotlyLines(value) as T;
  if (Array.isArray(value)) return value.map((v: unknown) => (typeof v === "string" ? plotlyLines(v) : v)) as unknown as T;
  return value;
}

/**
 * The traces as Plotly gets them: `name`, `text` and `hovertext` escaped, `<br>` kept in the last two (every
 * chart goes through this, see Chart). `hovertemplate` is markup the chart itself writes: a caller that puts user text into one escapes
 * it with {@link plotlyText}, or passes it as `text` and refers to it as `%{text}`.
 */
export function plotlySafeData<T extends Partial<PlotData>>(data: readonly T[]): T[] {
  return data.map((trace) => {
    // `hovertext` is a Plotly attribute that the PlotData type does not list.
    const safe: T & { hovertext?: Texts } = { ...trace };
    if (typeof trace.name === "string") safe.name = plotlyText(trace.name);
    if (trace.text !== undefined) safe.text = escapeTexts(trace.text);
    if (safe.hovertext !== undefined) safe.hovertext = escapeTexts(safe.hovertext);
    return safe;
  });
}
