/**
 * What the visit page offers for a recording without a finished analysis: "Analyse" (never started) with the
 * configuration its proposed sensor locations allow, or "Retry" (the newest analysis failed) with that
 * analysis' configuration, method and mapping. Nothing while one is queued or running, or once one is done.
 */
import { configName, recommendedConfiguration } from "@/lib/configurations";
import type { Schemas } from "@/api/client";

/** The start-analysis body (the API's `AnalysisIn`; `confirm_other_patient` left to its default). */
export type StartBody = Omit<Schemas["AnalysisIn"], "confirm_other_patient">;

type Analysis = Pick<Schemas["AnalysisOut"], "sensors" | "thigh" | "method" | "status" | "parameters">;
interface RecordingSensors {
  sensors: readonly { name: string; proposed_location: string | null }[];
}

export type NextAnalysis =
  | { kind: "analyse" | "retry"; body: StartBody; config: string }
  | { kind: "unmapped" }
  | { kind: "too_few_sensors"; count: number }
  | null;

export function nextAnalysis(recording: RecordingSensors, analyses: readonly Analysis[]): NextAnalysis {
  if (analyses.some((a) => a.status !== "failed")) return null;
  const [failed] = analyses; // newest first
  if (failed) {
    const stored: Partial<Record<string, string>> = failed.parameters.mapping ?? {};
    // every sensor of the recording, so one the failed run ignored stays ignored (not the upload's proposal)
    const mapping = Object.fromEntries(
      recording.sensors.map((s) => [s.name, stored[s.name] ?? null]),
    ) as NonNullable<StartBody["mapping"]>;
    const sensors = failed.sensors as 2 | 3 | 4;
    const thigh = (failed.thigh ?? null) as "left" | "right" | null;
    return {
      kind: "retry",
      body: { sensors, thigh, method: failed.method, mapping },
      config: configName(sensors, thigh, failed.method),
    };
  }
  // fewer than two sensors can never be mapped to both shanks: say so rather than offer a new mapping
  if (recording.sensors.length < 2) return { kind: "too_few_sensors", count: recording.sensors.length };
  const config = recommendedConfiguration(recording.sensors.map((s) => s.proposed_location));
  if (!config) return { kind: "unmapped" };
  return {
    kind: "analyse",
    body: { sensors: config.sensors, thigh: config.thigh, method: "best" },
    config: configName(config.sensors, config.thigh, "best"),
  };
}
