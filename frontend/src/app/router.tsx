import { createBrowserRouter, Outlet, RouterProvider, type RouteObject } from "react-router";
import { useState, type ReactNode } from "react";
import { RequireAuth } from "@/features/auth";
import { HomeRoute } from "./routes/home";
import { NotFoundRoute, RequireId } from "./routes/not-found";
import { AUTHENTICATOR_PATH } from "@/lib/paths";
import {
  AuthenticatorRoute,
  NewPatientRoute,
  PatientRoute,
  PatientsRoute,
  ReportRoute,
  SessionRoute,
  SettingsRoute,
  SignInRoute,
  UploadRoute,
  VisitRoute,
} from "./routes/pages";
import { RootErrorBoundary, RootRoute } from "./routes/root";

/** A record's page, or "not found" when the address' id cannot be one. */
function withId(param: string, what: string, page: ReactNode) {
  return (
    <RequireId param={param} what={what}>
      {page}
    </RequireId>
  );
}

export const routes: RouteObject[] = [
  {
    path: "/",
    element: <RootRoute />,
    errorElement: <RootErrorBoundary />,
    children: [
      { index: true, element: <HomeRoute /> },
      { path: "sign-in", element: <SignInRoute /> },
      {
        element: (
          <RequireAuth>
            <Outlet />
          </RequireAuth>
        ),
        children: [
          { path: "patients", element: <PatientsRoute /> },
          { path: "patients/new", element: <NewPatientRoute /> },
          { path: "patients/:patientId", element: withId("patientId", "patient", <PatientRoute />) },
          { path: "patients/:patientId/report", element: withId("patientId", "patient", <ReportRoute />) },
          { path: "visits/:visitId", element: withId("visitId", "visit", <VisitRoute />) },
          { path: "visits/:visitId/upload", element: withId("visitId", "visit", <UploadRoute />) },
          { path: "analyses/:analysisId", element: withId("analysisId", "session", <SessionRoute />) },
          { path: "settings", element: <SettingsRoute /> },
          { path: AUTHENTICATOR_PATH.slice(1), element: <AuthenticatorRoute /> },
        ],
      },
      { path: "*", element: <NotFoundRoute /> },
    ],
  },
];

export function AppRouter() {
  const [router] = useState(() => createBrowserRouter(routes));
  return <RouterProvider router={router} />;
}
