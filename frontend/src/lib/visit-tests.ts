/** The tests a visit records (the API's `VisitIn.test`), named for people: the visit form and the report. */
import type { Schemas } from "@/api/client";

export type VisitTest = Schemas["VisitIn"]["test"];

export const VISIT_TESTS: { value: VisitTest; label: string }[] = [
  { value: "straight_walk", label: "Straight walk" },
  { value: "timed_up_and_go", label: "Timed up and go" },
  { value: "free_walk", label: "Free walk" },
];

export function testLabel(test: string): string {
  return VISIT_TESTS.find((t) => t.value === test)?.label ?? test;
}
