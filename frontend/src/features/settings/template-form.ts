/**
 * The column-template form's logic: a preview of an uploaded sample's first rows, columns guessed from its
 * header, and the mapping the API takes (`ColumnMapping` of backend/gaitlab/importers/wide.py).
 */
import { KNOWN_LOCATIONS, type MappingColumn } from "./mapping";

export const UNITS = { acc: ["mps2", "g"], gyr: ["radps", "dps"] } as const;
export const UNIT_LABELS: Record<string, string> = { mps2: "m/s²", g: "g", radps: "rad/s", dps: "°/s" };
export const DELIMITERS = [
  { value: ",", label: "comma (,)" },
  { value: ";", label: "semicolon (;)" },
  { value: "\t", label: "tab" },
] as const;

export interface Sample {
  delimiter: string;
  header: string[];
  rows: string[][];
}

/** The first `rows` data rows of a sample file's text, split on the delimiter its header line uses most. */
export function parseSample(text: string, rows = 5): Sample {
  const lines = text.replace(/^\uFEFF/, "").split(/\r?\n/).filter((l) => l.trim() !== "");
  const first = lines[0] ?? "";
  const count = (d: string) => first.split(d).length - 1;
  const delimiter = [",", ";", "\t"].reduce((best, d) => (count(d) > count(best) ? d : best), ",");
  const split = (line: string) => line.split(delimiter).map((cell) => cell.trim().replace(/^"(.*)"$/, "$1"));
  return { delimiter, header: split(first), rows: lines.slice(1, rows + 1).map(split) };
}

const SIDE = { l: "left", left: "left", r: "right", right: "right" } as const;
const SEGMENT: Record<string, string> = { shank: "shank", shin: "shank", ankle: "shank", thigh: "thigh", foot: "foot" };

/** The sensor location a column name suggests ("left_shank_acc_x", "imu_ankle_l_ax", "RS gyro z"), or "". */
export function guessLocation(name: string): string {
  const lower = name.toLowerCase();
  const known = KNOWN_LOCATIONS.find((loc) => lower.includes(loc));
  if (known) return known;
  const tokens = lower.split(/[^a-z]+/).filter(Boolean);
  const side = tokens.map((t) => SIDE[t as keyof typeof SIDE]).find(Boolean);
  const segment = tokens.map((t) => SEGMENT[t]).find(Boolean);
  const guess = side && segment ? `${side}_${segment}` : "";
  return (KNOWN_LOCATIONS as readonly string[]).includes(guess) ? guess : "";
}

/** acc/gyr and the axis a column name suggests ("acc_x", "ax", "gyr z", "gyroY"), or null. */
export function guessQuantityAxis(name: string): { quantity: "acc" | "gyr"; axis: "x" | "y" | "z" } | null {
  const lower = name.toLowerCase();
  const m = /(acc\w*?|gyr\w*?|\ba|\bg|_a|_g)[\s_-]?([xyz])$/.exec(lower);
  if (!m) return null;
  const q = m[1] ?? "";
  const quantity = q.includes("g") && !q.includes("acc") ? "gyr" : "acc";
  return { quantity, axis: (m[2] ?? "x") as "x" | "y" | "z" };
}

/** The time column of a header: the first named like a time, else the first column. */
export function guessTimeColumn(header: readonly string[]): string {
  return header.find((h) => /^(time|t|timestamp|time_s|seconds?)\b/i.test(h.trim())) ?? header[0] ?? "";
}

/** One mapping row per header column that looks like a sensor axis (acc in m/s², gyr in rad/s to start). */
export function guessColumns(header: readonly string[]): MappingColumn[] {
  return header.flatMap((column) => {
    const qa = guessQuantityAxis(column);
    if (!qa) return [];
    return [{ column, location: guessLocation(column), ...qa, unit: UNITS[qa.quantity][0] }];
  });
}

export interface TemplateDraft {
  time_column: string;
  time_unit: "s" | "ms" | "us";
  delimiter: string;
  columns: MappingColumn[];
  optional_locations: string[];
}

/** Locations of the draft's columns, in order of appearance. */
export function draftLocations(columns: readonly MappingColumn[]): string[] {
  return [...new Set(columns.map((c) => c.location).filter((l) => l !== ""))];
}

/** What is still missing before the API can take the draft (it checks the rest), or null. */
export function draftProblem(draft: TemplateDraft): string | null {
  if (draft.time_column.trim() === "") return "Give the time column.";
  if (draft.columns.length === 0) return "Map at least one sensor's six columns.";
  const unnamed = draft.columns.findIndex((c) => c.column.trim() === "" || c.location === "");
  if (unnamed >= 0) return `Row ${String(unnamed + 1)}: give the column and its sensor.`;
  for (const location of draftLocations(draft.columns)) {
    const have = new Set(draft.columns.filter((c) => c.location === location).map((c) => `${c.quantity}_${c.axis}`));
    const missing = ["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"].filter((k) => !have.has(k));
    if (missing.length > 0) return `${location} needs all six columns: ${missing.join(", ")} missing.`;
  }
  return null;
}

/** The mapping of `POST /settings/column-templates` (its name is the template's; optional sensors only among the mapped ones). */
export function draftToMapping(draft: TemplateDraft): Record<string, unknown> {
  const locations = new Set(draftLocations(draft.columns));
  return {
    time_column: draft.time_column.trim(),
    time_unit: draft.time_unit,
    delimiter: draft.delimiter,
    columns: draft.columns.map((c) => ({ ...c, column: c.column.trim() })),
    optional_locations: draft.optional_locations.filter((l) => locations.has(l)),
  };
}
