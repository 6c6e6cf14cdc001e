import { screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { VisitStatusNote } from "./components/visit-status";
import { visitStatus } from "./visit-status";

const sensor = (name: string, proposed_location: string | null) => ({ name, proposed_location });
const shanks = { sensors: [sensor("LS", "left_shank"), sensor("RS", "right_shank")] };
const head = { sensors: [sensor("head", null)] };
const analysis = (status: "queued" | "running" | "done" | "failed") => ({
  status,
  sensors: 2,
  thigh: null,
  method: "best",
  parameters: {},
});

describe("visitStatus (newuser2 item 12: which visits have a result)", () => {
  it("a visit with a finished analysis has a result, whatever its other recordings", () => {
    expect(visitStatus([shanks, head], [[analysis("done")], []])).toBe("result");
  });
  it("a one-sensor recording cannot be analysed; a two-shank one not analysed yet", () => {
    expect(visitStatus([head], [[]])).toBe("cannot_analyse");
    expect(visitStatus([shanks], [[]])).toBe("not_analysed");
    expect(visitStatus([shanks, head], [[], []])).toBe("not_analysed");
  });
  it("running, failed, no recording, and unknown while the analyses load", () => {
    expect(visitStatus([shanks], [[analysis("running"), analysis("failed")]])).toBe("running");
    expect(visitStatus([shanks], [[analysis("failed")]])).toBe("failed");
    expect(visitStatus([], [])).toBe("no_recording");
    expect(visitStatus([shanks], [undefined])).toBeUndefined();
  });
});

describe("VisitStatusNote", () => {
  it("says after the visit that its only recording cannot be analysed", async () => {
    mockFetch((input) => {
      const url = input instanceof Request ? input.url : String(input);
      const path = new URL(url, "http://localhost").pathname;
      if (path === "/api/v1/visits/v1/recordings") return Promise.resolve(jsonResponse({ items: [{ id: "r1", ...head }] }));
      if (path === "/api/v1/recordings/r1/analyses") return Promise.resolve(jsonResponse({ items: [] }));
      return Promise.resolve(jsonResponse({}, 404));
    });
    renderWithProviders(<VisitStatusNote visitId="v1" />);
    expect(await screen.findByText(/no result: cannot be analysed \(fewer than two sensors\)/)).toBeInTheDocument();
  });
});
