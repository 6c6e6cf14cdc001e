import { isPelvisLocation, LEG_LOCATIONS, LOCATION_LABELS, PELVIS_LABEL } from "@/lib/configurations";
import type { FoundSensor } from "../proposals";

/**
 * What choosing the pelvis maps the sensor to: its own pelvis name when the file or the clinic's registry gives
 * one (lumbar, sacrum: the session then says which sensor it was), else "pelvis".
 */
export function pelvisValueFor(sensor: FoundSensor): string {
  if (isPelvisLocation(sensor.proposed_location)) return sensor.proposed_location;
  if (isPelvisLocation(sensor.remembered_location)) return sensor.remembered_location;
  if (isPelvisLocation(sensor.name)) return sensor.name;
  return "pelvis";
}

/** The location picker of one sensor: a leg location, the pelvis (one choice for its names), or ignored. */
export function LocationSelect({
  id,
  sensor,
  value,
  disabled,
  onChange,
}: {
  id: string;
  sensor: FoundSensor;
  value: string | null;
  disabled?: boolean;
  onChange: (location: string | null) => void;
}) {
  const proposed = (loc: string) =>
    (loc === "pelvis" ? isPelvisLocation(sensor.proposed_location) : sensor.proposed_location === loc)
      ? " (proposed)"
      : "";
  return (
    <select
      id={id}
      value={isPelvisLocation(value) ? "pelvis" : (value ?? "")}
      disabled={disabled}
      onChange={(e) => {
        const chosen = e.target.value;
        onChange(chosen === "pelvis" ? pelvisValueFor(sensor) : chosen || null);
      }}
    >
      <option value="">not a leg or pelvis sensor (ignore)</option>
      {LEG_LOCATIONS.map((loc) => (
        <option key={loc} value={loc}>
          {LOCATION_LABELS[loc]}
          {proposed(loc)}
        </option>
      ))}
      <option value="pelvis">
        {PELVIS_LABEL}
        {proposed("pelvis")}
      </option>
    </select>
  );
}
