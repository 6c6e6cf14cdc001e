import { createBrowserRouter, Outlet, RouterProvider, type RouteObject } from "react-router";
import { useState } from "react";
import { RequireAuth } from "@/features/auth";
import { HomeRoute } from "./routes/home";
import { NotFoundRoute } from "./routes/not-found";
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
          { path: "patients/:patientId", element: <PatientRoute /> },
          { path: "patients/:patientId/report", element: <ReportRoute /> },
          { path: "visits/:visitId", element: <VisitRoute /> },
          { path: "visits/:visitId/upload", element: <UploadRoute /> },
          { path: "analyses/:analysisId", element: <SessionRoute /> },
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
