/** How the wizard presents the sensors of an upload: the proposed mapping and where each proposal comes from. */

export interface FoundSensor {
  name: string;
  proposed_location: string | null;
  proposed_from?: "remembered" | "file" | null;
  remembered_location?: string | null;
  device_id: string | null;
}

/** The mapping the wizard starts from: every sensor at its proposed location (null: ignore it). */
export function initialMapping(sensors: readonly FoundSensor[]): Record<string, string | null> {
  return Object.fromEntries(sensors.map((s) => [s.name, s.proposed_location]));
}

/** Formats whose locations come from where the columns are, not from names in the file. */
const LOCATION_FROM_LAYOUT: Record<string, string> = {
  hugadb: "from the column positions of the HuGaDB format",
  wide_csv: "from the column mapping",
};

/** A short note for the sensor's row, or null when nothing is known about it. `format`: the recording's. */
export function proposalNote(sensor: FoundSensor, format?: string): string | null {
  if (sensor.proposed_from === "remembered") {
    if (sensor.proposed_location !== null) return "remembered for this device";
    return sensor.remembered_location
      ? `remembered as ${sensor.remembered_location.replaceAll("_", " ")} (not a leg or pelvis location)`
      : "remembered for this device";
  }
  if (sensor.proposed_from === "file" || (sensor.proposed_from == null && sensor.proposed_location !== null)) {
    return (format !== undefined ? LOCATION_FROM_LAYOUT[format] : undefined) ?? "named in the file";
  }
  return sensor.device_id !== null ? "new device: choose its location (it will be remembered)" : null;
}
