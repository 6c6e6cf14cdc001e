import { QueryClient } from "@tanstack/react-query";
import { ApiError } from "@/api/errors";

const MAX_RETRIES = 2;

/**
 * Retry only failures that are likely to be transient: network errors and
 * gateway errors while the back end restarts. An ApiError with the error
 * envelope (4xx, 503 "database down", ...) is a real answer: show it at once.
 */
export function shouldRetry(failureCount: number, error: unknown): boolean {
  if (failureCount >= MAX_RETRIES) return false;
  if (error instanceof ApiError) {
    return error.status === 502 || error.status === 504;
  }
  return error instanceof TypeError;
}

export function createQueryClient(): QueryClient {
  return new QueryClient({
    defaultOptions: {
      queries: {
        retry: shouldRetry,
        staleTime: 30_000,
        refetchOnWindowFocus: false,
      },
      mutations: {
        retry: false,
      },
    },
  });
}
