import { Outlet, useRouteError } from "react-router";
import { ErrorMessage } from "@/components/error-message";
import { Layout } from "@/components/layout";
import { AccountMenu } from "@/features/auth";

export function RootRoute() {
  return (
    <Layout account={<AccountMenu />}>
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
