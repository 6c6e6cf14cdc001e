/** Pure helpers of the clinic settings: device ids, locations and column mappings (mirroring the API's rules). */

/** Locations offered in the sensor registry; the first four are the ones the gait analysis uses. */
export const KNOWN_LOCATIONS = [
  "left_shank",
  "right_shank",
  "left_thigh",
  "right_thigh",
  "left_foot",
  "right_foot",
  "lumbar",
  "chest",
  "head",
  "left_wrist",
  "right_wrist",
] as const;

const MAC = /^[0-9A-F]{12}$/;
const DEVICE_ID = /^[A-Z0-9][A-Z0-9._:-]*$/;
const LOCATION = /^[a-z][a-z_]*$/;

/** The API's spelling of a device id: a MAC as EB:94:2C:ED:94:72, a serial upper-cased; null if invalid. */
export function normaliseDeviceId(raw: string): string | null {
  const text = raw.trim().toUpperCase();
  const bare = text.replace(/[:\-.]/g, "");
  if (MAC.test(bare)) return (bare.match(/../g) ?? []).join(":");
  if (text === "" || text.length > 64 || !DEVICE_ID.test(text)) return null;
  return text;
}

export function isLocation(value: string): boolean {
  return value.length <= 40 && LOCATION.test(value);
}

/** "left_shank" → "Left shank". */
export function locationLabel(location: string): string {
  const words = location.replaceAll("_", " ");
  return words.charAt(0).toUpperCase() + words.slice(1);
}

export interface MappingColumn {
  column: string;
  location: string;
  quantity: "acc" | "gyr";
  axis: "x" | "y" | "z";
  unit: string;
}

export interface MappingDraft {
  time_column: string;
  time_unit: "s" | "ms" | "us";
  delimiter: string;
  columns: MappingColumn[];
}

/** A starting point for the JSON editor: one shank's six columns, named `<prefix>_acc_x` … */
export function starterMapping(locations: readonly string[] = ["left_shank", "right_shank"]): MappingDraft {
  const columns: MappingColumn[] = [];
  for (const location of locations) {
    for (const [quantity, unit] of [
      ["acc", "mps2"],
      ["gyr", "radps"],
    ] as const) {
      for (const axis of ["x", "y", "z"] as const) {
        columns.push({ column: `${location}_${quantity}_${axis}`, location, quantity, axis, unit });
      }
    }
  }
  return { time_column: "time", time_unit: "s", delimiter: ",", columns };
}

export type ParsedMapping = { ok: true; value: Record<string, unknown> } | { ok: false; error: string };

/** Parse the JSON textarea; only the JSON shape is checked here, the API checks the mapping itself. */
export function parseMappingJson(text: string): ParsedMapping {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (e) {
    return { ok: false, error: `Not valid JSON: ${e instanceof Error ? e.message : String(e)}` };
  }
  if (typeof value !== "object" || value === null || Array.isArray(value)) {
    return { ok: false, error: "The mapping must be a JSON object with time_column and columns." };
  }
  return { ok: true, value: value as Record<string, unknown> };
}

/** "2 sensors (left_shank, right_shank) · time: time (s) · ','" for the template list. */
export function mappingSummary(mapping: Record<string, unknown>): string {
  const columns = Array.isArray(mapping["columns"]) ? (mapping["columns"] as unknown[]) : [];
  const locations = [
    ...new Set(
      columns.flatMap((c) =>
        typeof c === "object" && c !== null && typeof (c as Record<string, unknown>)["location"] === "string"
          ? [(c as Record<string, string>)["location"] ?? ""]
          : [],
      ),
    ),
  ];
  const time = typeof mapping["time_column"] === "string" ? mapping["time_column"] : "?";
  const unit = typeof mapping["time_unit"] === "string" ? mapping["time_unit"] : "s";
  const delimiter = typeof mapping["delimiter"] === "string" ? mapping["delimiter"] : ",";
  const n = locations.length;
  return `${String(n)} sensor${n === 1 ? "" : "s"} (${locations.join(", ")}) · time: ${time} (${unit}) · '${delimiter}'`;
}
