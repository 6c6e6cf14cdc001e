import type { ReactNode } from "react";
import { Navigate, useLocation } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { useMe } from "../api/auth";

/** Where to go after signing in: only same-app paths, never another origin. */
export function safeNext(next: string | null): string {
  if (!next?.startsWith("/") || next.startsWith("//")) return "/patients";
  return next;
}

/** Renders its children for a signed-in user; redirects to /sign-in (with ?next=) on a 401. */
export function RequireAuth({ children }: { children: ReactNode }) {
  const me = useMe();
  const location = useLocation();
  if (me.error instanceof ApiError && me.error.status === 401) {
    const next = encodeURIComponent(location.pathname + location.search);
    return <Navigate to={`/sign-in?next=${next}`} replace />;
  }
  if (me.isPending) return <Spinner label="Checking your sign-in…" />;
  if (me.isError) {
    return (
      <ErrorMessage
        error={me.error}
        title="Could not check your sign-in"
        onRetry={() => void me.refetch()}
      />
    );
  }
  return <>{children}</>;
}
