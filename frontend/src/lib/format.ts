/** Display helper for optional identifiers such as migration revisions. */
export function orNone(value: string | null | undefined, fallback = "none"): string {
  return value === null || value === undefined || value === "" ? fallback : value;
}

/** "14 Mar 2026" in the user's locale (dates of visits). */
export function formatDate(iso: string): string {
  return new Date(iso).toLocaleDateString(undefined, { year: "numeric", month: "short", day: "numeric" });
}

export function formatDateTime(iso: string): string {
  return new Date(iso).toLocaleString(undefined, { dateStyle: "medium", timeStyle: "short" });
}

/** "2026-11-03 10:00": an API timestamp's date and time as the server writes them in reports (the API's clock,
 * not the browser's), so a page mixing server-built tables and its own cells shows one date format. */
export function isoDateTime(iso: string): string {
  return `${iso.slice(0, 10)} ${iso.slice(11, 16)}`;
}

/** A number with a fixed number of decimals, or an en dash when missing. */
export function fmt(value: number | null | undefined, digits = 2): string {
  return value === null || value === undefined || !Number.isFinite(value) ? "–" : value.toFixed(digits);
}

/** A stored measurement as it was typed: `min`–`max` decimals, no trailing zeros past `min` (1.725 → "1.725",
 * 1.7 → "1.70", 0.43 → "0.43"). */
export function fmtStored(value: number | null | undefined, min = 2, max = 3): string {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  const text = value.toFixed(max);
  const trimmed = text.replace(/0+$/, "");
  const decimals = trimmed.length - trimmed.indexOf(".") - 1;
  return decimals >= min ? trimmed.replace(/\.$/, "") : value.toFixed(min);
}

/** A value for a datetime-local input (local time, minutes). */
export function toLocalInput(date: Date): string {
  const pad = (n: number) => String(n).padStart(2, "0");
  return `${String(date.getFullYear())}-${pad(date.getMonth() + 1)}-${pad(date.getDate())}T${pad(date.getHours())}:${pad(date.getMinutes())}`;
}

/** A datetime-local value as ISO 8601 with the browser's UTC offset. */
export function localInputToIso(value: string): string {
  const date = new Date(value);
  const offset = -date.getTimezoneOffset();
  const sign = offset >= 0 ? "+" : "-";
  const pad = (n: number) => String(Math.floor(Math.abs(n))).padStart(2, "0");
  return `${value.length === 16 ? `${value}:00` : value}${sign}${pad(offset / 60)}:${pad(offset % 60)}`;
}

/** A file size as people read it: "812 bytes", "14 kB", "5.45 MB" (never "0.00 MB" for a small file). */
export function fileSize(bytes: number): string {
  if (bytes < 1000) return `${String(bytes)} bytes`;
  if (bytes < 1e6) return `${String(Math.round(bytes / 1000))} kB`;
  return `${(bytes / 1e6).toFixed(2)} MB`;
}
