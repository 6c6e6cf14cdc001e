/**
 * The back end's error envelope: every non-2xx JSON response from /api has
 * the shape {"error": <machine-readable code>, "detail": <human-readable text>}.
 */
export interface ApiErrorBody {
  error: string;
  detail: string;
}

export function isApiErrorBody(value: unknown): value is ApiErrorBody {
  if (typeof value !== "object" || value === null) return false;
  const record = value as Record<string, unknown>;
  return typeof record["error"] === "string" && typeof record["detail"] === "string";
}

/** Thrown by API helpers for any non-2xx response. */
export class ApiError extends Error {
  override readonly name = "ApiError";
  readonly status: number;
  readonly code: string;
  readonly detail: string;

  constructor(status: number, code: string, detail: string) {
    super(`${code}: ${detail}`);
    this.status = status;
    this.code = code;
    this.detail = detail;
  }

  /**
   * Build an ApiError from a failed response and whatever body openapi-fetch
   * parsed from it (JSON if possible, otherwise text, otherwise undefined).
   */
  static fromResponse(response: Response, body: unknown): ApiError {
    if (isApiErrorBody(body)) {
      return new ApiError(response.status, body.error, body.detail);
    }
    const detail =
      typeof body === "string" && body.trim() !== ""
        ? body.trim().slice(0, 500)
        : `The server answered ${String(response.status)}${response.statusText ? ` ${response.statusText}` : ""}.`;
    return new ApiError(response.status, `http_${String(response.status)}`, detail);
  }
}
