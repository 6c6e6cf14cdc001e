import { fmt } from "@/lib/format";
import type { SessionMetrics } from "../api/sessions";

/** What the text reads of the metrics: `pelvis_rotation` (absent in an analysis made before it existed). */
type WithPelvisRotation = Pick<SessionMetrics, "pelvis_rotation">;

const SENSOR_NAMES: Record<string, string> = {
  lumbar: "the lumbar sensor (lower back)",
  sacrum: "the sacrum sensor",
  pelvis: "the pelvis sensor",
};

/**
 * Where the pelvis' rotation in the step lengths came from, in plain words; null for an analysis made before
 * the field existed (nothing known).
 */
export function pelvisRotationText(metrics: WithPelvisRotation, sensors: number): string | null {
  const pelvis = metrics.pelvis_rotation;
  if (!pelvis) return null;
  const size = pelvis.amplitude_deg === null ? "" : ` (±${fmt(pelvis.amplitude_deg, 1)}° over a stride)`;
  if (pelvis.source === "thighs") {
    return `Pelvis rotation: estimated from the thigh sensors${size}; the step lengths include how far the leading hip is ahead at each heel strike.`;
  }
  if (pelvis.source !== null) {
    const sensor = SENSOR_NAMES[pelvis.source] ?? `the ${pelvis.source} sensor`;
    return `Pelvis rotation: measured by ${sensor}${size}; the step lengths include how far the leading hip is ahead at each heel strike.`;
  }
  if (sensors === 2) return "Pelvis rotation: not used (the 2-sensor step lengths do not model the hips).";
  return "Pelvis rotation: not measured (no pelvis sensor on the legs' clock); the step lengths take both hips side by side.";
}

export function PelvisRotationNote({ metrics, sensors }: { metrics: WithPelvisRotation; sensors: number }) {
  const text = pelvisRotationText(metrics, sensors);
  return text === null ? null : <p className="muted">{text}</p>;
}
