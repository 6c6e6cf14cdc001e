import { createBrowserRouter, RouterProvider, type RouteObject } from "react-router";
import { useState } from "react";
import { HomeRoute } from "./routes/home";
import { NotFoundRoute } from "./routes/not-found";
import { RootErrorBoundary, RootRoute } from "./routes/root";

export const routes: RouteObject[] = [
  {
    path: "/",
    element: <RootRoute />,
    errorElement: <RootErrorBoundary />,
    children: [
      { index: true, element: <HomeRoute /> },
      { path: "*", element: <NotFoundRoute /> },
    ],
  },
];

export function AppRouter() {
  const [router] = useState(() => createBrowserRouter(routes));
  return <RouterProvider router={router} />;
}
