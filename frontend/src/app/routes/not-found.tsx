import { useEffect } from "react";
import { Link } from "react-router";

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
