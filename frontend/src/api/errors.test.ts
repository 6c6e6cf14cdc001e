import { describe, expect, it } from "vitest";
import { shouldRetry } from "@/lib/query-client";
import { ApiError, isApiErrorBody } from "./errors";

describe("ApiError.fromResponse", () => {
  it("uses the error envelope when present", () => {
    const error = ApiError.fromResponse(new Response(null, { status: 422 }), {
      error: "invalid_recording",
      detail: "Sample rate missing.",
    });
    expect(error).toMatchObject({ status: 422, code: "invalid_recording", detail: "Sample rate missing." });
  });

  it("falls back to text or status for bodies without the envelope", () => {
    expect(ApiError.fromResponse(new Response(null, { status: 502 }), "Bad Gateway\n").detail).toBe("Bad Gateway");
    const bare = ApiError.fromResponse(new Response(null, { status: 500, statusText: "Internal Server Error" }), undefined);
    expect(bare.code).toBe("http_500");
    expect(bare.detail).toBe("The server answered 500 Internal Server Error.");
  });

  it("recognises only well-formed envelopes", () => {
    expect(isApiErrorBody({ error: "x", detail: "y" })).toBe(true);
    expect(isApiErrorBody({ detail: [{ msg: "field required" }] })).toBe(false);
    expect(isApiErrorBody(null)).toBe(false);
  });
});

describe("shouldRetry", () => {
  it("retries network and gateway errors a bounded number of times", () => {
    expect(shouldRetry(0, new TypeError("Failed to fetch"))).toBe(true);
    expect(shouldRetry(0, new ApiError(502, "http_502", "Bad Gateway"))).toBe(true);
    expect(shouldRetry(2, new TypeError("Failed to fetch"))).toBe(false);
  });

  it("does not retry real API answers", () => {
    expect(shouldRetry(0, new ApiError(503, "database_unavailable", "down"))).toBe(false);
    expect(shouldRetry(0, new ApiError(404, "not_found", "missing"))).toBe(false);
  });
});
