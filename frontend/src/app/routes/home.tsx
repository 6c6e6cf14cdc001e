import { useEffect } from "react";
import { Link } from "react-router";
import { ApiError } from "@/api/errors";
import { Spinner } from "@/components/spinner";
import { useMe } from "@/features/auth";
import { HealthPanel } from "@/features/health";

/**
 * The start page. Signed out: what GaitLab is and a sign-in link (no system details: versions and migration
 * hashes are for the clinic's staff). Signed in: the way to the patients, and the system status.
 */
export function HomeRoute() {
  const me = useMe();
  useEffect(() => {
    document.title = "Overview · GaitLab";
  }, []);
  const signedOut = me.error instanceof ApiError && me.error.status === 401;

  return (
    <>
      <h1>Overview</h1>
      {me.isPending ? (
        <Spinner label="Checking your sign-in…" />
      ) : me.data ? (
        <div className="stack">
          <section className="card" aria-labelledby="home-welcome">
            <h2 id="home-welcome">Welcome, {me.data.display_name}</h2>
            <p>
              <Link className="button button--primary" to="/patients">
                Go to the patients
              </Link>
            </p>
          </section>
          <HealthPanel />
        </div>
      ) : (
        <section className="card" aria-labelledby="home-sign-in">
          <h2 id="home-sign-in">Gait analysis for the clinic</h2>
          <p>
            Upload the IMU recordings of a patient&apos;s walk and follow step length, cadence and symmetry from visit
            to visit. {signedOut ? "Sign in with your clinic account to start." : "Sign in to start."}
          </p>
          <p>
            <Link className="button button--primary" to="/sign-in">
              Sign in
            </Link>
          </p>
        </section>
      )}
    </>
  );
}
