import { Outlet, useRouteError } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { Layout } from "@/components/layout";
import { ApiError } from "@/api/errors";
import { AccountMenu, useCachedMe } from "@/features/auth";

export function RootRoute() {
  // the cache only: the page (home, RequireAuth) asks; a known 401 hides the nav links that need a sign-in
  const me = useCachedMe();
  const signedOut = me.error instanceof ApiError && me.error.status === 401;
  return (
    <Layout account={<AccountMenu />} signedOut={signedOut}>
      <Outlet />
    </Layout>
  );
}

/** Shown when a route throws while rendering or loading. */
export function RootErrorBoundary() {
  const error = useRouteError();
  return (
    <Layout>
      <h1>Something went wrong</h1>
      <ErrorMessage error={error} title="This page could not be displayed" />
    </Layout>
  );
}
