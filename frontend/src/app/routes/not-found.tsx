import { useEffect, type ReactNode } from "react";
import { Link, useParams } from "react-router";

export function NotFoundRoute() {
  useEffect(() => {
    document.title = "Page not found · GaitLab";
  }, []);

  return (
    <>
      <h1>Page not found</h1>
      <p>
        There is no page at this address. <Link to="/">Go to the overview</Link>.
      </p>
    </>
  );
}

const UUID = /^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$/i;

/** Whether an address segment can be a record's id (patients, visits and analyses have UUIDs). */
export function isUuid(value: string): boolean {
  return UUID.test(value);
}

/** "No visit at this address": a record's page whose id cannot be one, with the way back to the patients. */
export function RecordNotFound({ what }: { what: string }) {
  useEffect(() => {
    document.title = `${what.charAt(0).toUpperCase()}${what.slice(1)} not found · GaitLab`;
  }, [what]);
  return (
    <>
      <h1>{`${what.charAt(0).toUpperCase()}${what.slice(1)} not found`}</h1>
      <p>
        There is no {what} at this address: the link may be cut short or mistyped.{" "}
        <Link to="/patients">Go to the patients</Link> to find it.
      </p>
    </>
  );
}

/**
 * Renders its page only when the address' `param` is a UUID; otherwise a plain "not found" page, before any
 * request (the API would answer with its validation text) and without the page's actions.
 */
export function RequireId({ param, what, children }: { param: string; what: string; children: ReactNode }) {
  const value = useParams()[param] ?? "";
  return isUuid(value) ? children : <RecordNotFound what={what} />;
}
