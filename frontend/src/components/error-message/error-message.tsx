import { ApiError, isApiErrorBody } from "@/api/errors";
import "./error-message.css";

interface ErrorMessageProps {
  /** An ApiError, a raw `{"error", "detail"}` body, or any thrown value. */
  error: unknown;
  /** Short summary shown above the detail. */
  title?: string;
  /** Optional retry action; renders a "Try again" button. */
  onRetry?: () => void;
}

interface Described {
  code: string | null;
  detail: string;
}

function describe(error: unknown): Described {
  if (error instanceof ApiError) return { code: error.code, detail: error.detail };
  if (isApiErrorBody(error)) return { code: error.error, detail: error.detail };
  if (error instanceof TypeError) {
    return { code: null, detail: "Could not reach the GaitLab server. Check the network connection." };
  }
  if (error instanceof Error && error.message) return { code: null, detail: error.message };
  return { code: null, detail: "An unexpected error occurred." };
}

/** Renders the API's error shape `{"error": code, "detail": text}` accessibly. */
export function ErrorMessage({ error, title = "Something went wrong", onRetry }: ErrorMessageProps) {
  const { code, detail } = describe(error);
  return (
    <div className="error-message" role="alert">
      <p className="error-message__title">{title}</p>
      <p className="error-message__detail">{detail}</p>
      {code !== null && (
        <p className="error-message__code">
          Error code: <code>{code}</code>
        </p>
      )}
      {onRetry && (
        <button type="button" className="button button--secondary" onClick={onRetry}>
          Try again
        </button>
      )}
    </div>
  );
}
