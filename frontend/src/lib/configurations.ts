/** Sensor configurations the analysis supports, and which ones a set of mapped leg locations allows. */

import type { Schemas } from "@/api/client";
import { methodLabel } from "./methods";

/** A location the analysis takes (a leg or the pelvis): `AnalysisIn.mapping`'s values in the generated API types. */
export type AnalysedLocation = NonNullable<NonNullable<Schemas["AnalysisIn"]["mapping"]>[string]>;

/**
 * Where each location the API takes is worn, legs in the order they are offered. Typed against the generated
 * schema, so tsc fails here when the API gains, loses or renames a location. A sensor on the pelvis has the names
 * the importers give it (APDM's "Lumbar", Physilog's SA = sacrum): one place for the analysis, which uses at most
 * one such sensor for the pelvis' rotation.
 */
const WORN_ON = {
  left_shank: "leg",
  right_shank: "leg",
  left_thigh: "leg",
  right_thigh: "leg",
  pelvis: "pelvis",
  sacrum: "pelvis",
  lumbar: "pelvis",
} as const satisfies Record<AnalysedLocation, "leg" | "pelvis">;

type WornOn<P> = { [L in AnalysedLocation]: (typeof WORN_ON)[L] extends P ? L : never }[AnalysedLocation];
export type LegLocation = WornOn<"leg">;
export type PelvisLocation = WornOn<"pelvis">;

const PART_OF: ReadonlyMap<string, "leg" | "pelvis"> = new Map(Object.entries(WORN_ON));

export function isLegLocation(value: string | null | undefined): value is LegLocation {
  return PART_OF.get(value ?? "") === "leg";
}

export function isPelvisLocation(value: string | null | undefined): value is PelvisLocation {
  return PART_OF.get(value ?? "") === "pelvis";
}

export const LEG_LOCATIONS: readonly LegLocation[] = Object.keys(WORN_ON).filter(isLegLocation);
export const PELVIS_LOCATIONS: readonly PelvisLocation[] = Object.keys(WORN_ON).filter(isPelvisLocation);

export const LOCATION_LABELS: Record<LegLocation, string> = {
  left_shank: "Left shank",
  right_shank: "Right shank",
  left_thigh: "Left thigh",
  right_thigh: "Right thigh",
};

export const PELVIS_LABEL = "Pelvis (lumbar / sacrum)";

/** A location the analysis takes (a leg or the pelvis); anything else is sent as null (ignored). */
export function analysedLocation(value: string | null | undefined): AnalysedLocation | null {
  return isLegLocation(value) || isPelvisLocation(value) ? value : null;
}

export interface Configuration {
  sensors: 2 | 3 | 4;
  thigh: "left" | "right" | null;
  key: string;
  label: string;
}

const ALL: Configuration[] = [
  { sensors: 4, thigh: null, key: "4", label: "4 sensors: both shanks and both thighs" },
  { sensors: 3, thigh: "left", key: "3-left", label: "3 sensors: both shanks and the left thigh" },
  { sensors: 3, thigh: "right", key: "3-right", label: "3 sensors: both shanks and the right thigh" },
  { sensors: 2, thigh: null, key: "2", label: "2 sensors: both shanks" },
];

function needs(config: Configuration): LegLocation[] {
  if (config.sensors === 4) return [...LEG_LOCATIONS];
  if (config.sensors === 3) return ["left_shank", "right_shank", `${config.thigh ?? "left"}_thigh`];
  return ["left_shank", "right_shank"];
}

/** Configurations possible with these locations, richest first (4, then 3, then 2). */
export function possibleConfigurations(locations: Iterable<string | null>): Configuration[] {
  const have = new Set(locations);
  return ALL.filter((c) => needs(c).every((loc) => have.has(loc)));
}

/**
 * The recommended configuration: the richest one possible (more sensors measure more of the leg; the
 * 3-sensor one predicts the missing thigh). Undefined when not even both shanks are mapped.
 */
export function recommendedConfiguration(locations: Iterable<string | null>): Configuration | undefined {
  return possibleConfigurations(locations)[0];
}

/**
 * Locations given to more than one sensor (the API rejects such a mapping); the pelvis' names count as one
 * place, reported as "pelvis".
 */
export function duplicateLocations(mapping: Record<string, string | null>): string[] {
  const seen = new Map<string, number>();
  for (const value of Object.values(mapping)) {
    const loc = isPelvisLocation(value) ? "pelvis" : value;
    if (loc) seen.set(loc, (seen.get(loc) ?? 0) + 1);
  }
  return [...seen].filter(([, n]) => n > 1).map(([loc]) => loc);
}

/**
 * "4 sensors · improved estimator", "3 sensors (left thigh) · paper's method": how an analysis' configuration is
 * named to a clinician (the method by its label, never its API id).
 */
export function configName(sensors: number, thigh: string | null, method: string): string {
  return `${String(sensors)} sensors${thigh ? ` (${thigh} thigh)` : ""} · ${methodLabel(method)}`;
}

/** Why a recording with fewer than two sensors cannot be analysed, and what would be needed. */
export function tooFewSensors(count: number): string {
  const has = count === 0 ? "no sensor" : count === 1 ? "only one sensor" : `only ${String(count)} sensors`;
  return `This recording has ${has}: an analysis needs one on each shank (left and right; thighs optional).`;
}
