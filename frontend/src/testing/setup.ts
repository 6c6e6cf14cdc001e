import "@testing-library/jest-dom/vitest";
import { cleanup } from "@testing-library/react";
import { afterEach, beforeEach } from "vitest";
import { resetPlotly } from "./plotly-mock";

// Browsers resolve relative URLs such as "/api/health" against the page URL;
// Node's Request (used under jsdom) does not. Mirror the browser behaviour so
// the real API client, with baseUrl "", can run unmodified in tests.
const NodeRequest = globalThis.Request;
class BrowserLikeRequest extends NodeRequest {
  constructor(input: RequestInfo | URL, init?: RequestInit) {
    super(typeof input === "string" ? new URL(input, window.location.href) : input, init);
  }
}
globalThis.Request = BrowserLikeRequest;

afterEach(() => {
  cleanup();
  // the Plotly stand-in's record (plotly-mock.ts), whether or not the file mocks Plotly
  resetPlotly();
});

// A browser with a session: the sign-in cookie the back end sets (the auth probe asks only with it). A test of a
// signed-out visitor removes it.
beforeEach(() => {
  document.cookie = "gaitlab_csrf=test-csrf";
});
