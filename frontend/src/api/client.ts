import createClient from "openapi-fetch";
import { ApiError } from "./errors";
import type { components, paths } from "./schema";

/** The CSRF token the back end set at sign-in (cookie `gaitlab_csrf`), echoed in `X-CSRF-Token`. */
export function csrfToken(): string {
  const match = /(?:^|;\s*)gaitlab_csrf=([^;]*)/.exec(typeof document === "undefined" ? "" : document.cookie);
  return match?.[1] ? decodeURIComponent(match[1]) : "";
}

const UNSAFE_METHODS = new Set(["POST", "PUT", "PATCH", "DELETE"]);

/**
 * Typed API client. All URLs are relative ("/api/..."): in production the
 * FastAPI app serves this bundle and the API from the same origin; in
 * development Vite proxies /api to the back end (see vite.config.ts).
 */
export const api = createClient<paths>({
  baseUrl: "",
  // Resolve fetch at call time rather than at import time, so tests and
  // polyfills that replace globalThis.fetch are honoured.
  fetch: (request) => {
    // Double-submit CSRF protection: state-changing requests echo the gaitlab_csrf cookie.
    if (UNSAFE_METHODS.has(request.method.toUpperCase())) request.headers.set("X-CSRF-Token", csrfToken());
    return globalThis.fetch(request);
  },
  headers: { Accept: "application/json" },
});

export type Schemas = components["schemas"];

interface FetchResult<T> {
  data?: T;
  error?: unknown;
  response: Response;
}

/**
 * Turn an openapi-fetch result into data-or-throw, which is what TanStack
 * Query expects from a query function. Non-2xx responses become ApiError.
 */
export async function unwrap<T>(pending: Promise<FetchResult<T>>): Promise<T> {
  const { data, error, response } = await pending;
  if (!response.ok) {
    throw ApiError.fromResponse(response, error);
  }
  if (data === undefined) {
    throw new ApiError(response.status, "empty_response", "The server sent an empty response.");
  }
  return data;
}

/** For answers without a body (204): success is the response's status, not data; non-2xx becomes ApiError. */
export async function noContent(pending: Promise<{ error?: unknown; response: Response }>): Promise<void> {
  const { response, error } = await pending;
  if (!response.ok) throw ApiError.fromResponse(response, error);
}
