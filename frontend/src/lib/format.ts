/** Display helper for optional identifiers such as migration revisions. */
export function orNone(value: string | null | undefined, fallback = "none"): string {
  return value === null || value === undefined || value === "" ? fallback : value;
}
