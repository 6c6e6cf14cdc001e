import { ColumnTemplates } from "./column-templates";
import { SensorAssignments } from "./sensor-assignments";

/** Clinic settings: the sensor registry and the column-mapping templates. */
export function SettingsView() {
  return (
    <div className="stack">
      <SensorAssignments />
      <ColumnTemplates />
    </div>
  );
}
