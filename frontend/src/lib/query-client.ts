import { QueryCache, QueryClient } from "@tanstack/react-query";
import { ApiError } from "@/api/errors";
import { queryKeys } from "@/api/query-keys";

const MAX_RETRIES = 2;

/** Cache key of the signed-in user (GET /api/v1/auth/me). */
export const ME_QUERY_KEY = queryKeys.me;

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
  const client: QueryClient = new QueryClient({
    // A 401 from any query means the session ended: re-check who is signed in, so the
    // sign-in guard (which watches that query) sends the user to the sign-in page.
    queryCache: new QueryCache({
      onError: (error, query) => {
        const isMe = query.queryKey[0] === ME_QUERY_KEY[0] && query.queryKey[1] === ME_QUERY_KEY[1];
        if (error instanceof ApiError && error.status === 401 && !isMe) {
          void client.invalidateQueries({ queryKey: ME_QUERY_KEY });
        }
      },
    }),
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
  return client;
}
