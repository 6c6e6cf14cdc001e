/** The visit-date axis of the trend charts. */
import type { Axis } from "plotly.js-dist-min";

const DAY_MS = 86_400_000;
const PAD_DAYS = 3;

/**
 * Axis settings for these visit dates: over less than ten days (one visit, or an OFF and an ON visit of one
 * week) the ticks are whole days, a few days either side — Plotly's own choice for a single date is a range
 * of milliseconds. Longer spans keep Plotly's ticks (days, months or years), labelled with the date.
 */
export function visitDateAxis(dates: readonly (string | null | undefined)[]): Axis {
  const times = dates.filter((d): d is string => typeof d === "string").map((d) => Date.parse(d));
  const finite = times.filter((t) => Number.isFinite(t));
  if (finite.length === 0) return {};
  const lo = Math.min(...finite);
  const hi = Math.max(...finite);
  if (hi - lo >= 10 * DAY_MS) return { tickformat: "%d %b %Y" };
  const day = (t: number) => new Date(t).toISOString().slice(0, 10);
  return {
    range: [day(lo - PAD_DAYS * DAY_MS), day(hi + (PAD_DAYS + 1) * DAY_MS)],
    dtick: DAY_MS,
    tickformat: "%d %b",
  };
}
