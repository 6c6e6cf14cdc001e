import type { ReactNode } from "react";
import { Link, NavLink } from "react-router";
import "./layout.css";

interface LayoutProps {
  children: ReactNode;
  /** Signed-in user and sign-out (supplied by the app; absent on error pages). */
  account?: ReactNode;
  /** Nobody is signed in: the nav leaves out the pages that need a sign-in. */
  signedOut?: boolean;
}

const navItems = [
  { to: "/patients", label: "Patients", end: false, signIn: true },
  { to: "/settings", label: "Settings", end: false, signIn: true },
  { to: "/", label: "Status", end: true, signIn: false },
] as const;

export function Layout({ children, account, signedOut = false }: LayoutProps) {
  return (
    <div className="layout">
      <a className="skip-link" href="#main-content">
        Skip to main content
      </a>
      <header className="layout__header">
        <div className="layout__bar">
          <Link to="/" className="layout__brand">
            GaitLab
          </Link>
          <nav aria-label="Main" className="layout__nav">
            <ul>
              {navItems.filter((item) => !(signedOut && item.signIn)).map((item) => (
                <li key={item.to}>
                  <NavLink to={item.to} end={item.end}>
                    {item.label}
                  </NavLink>
                </li>
              ))}
            </ul>
          </nav>
          {account}
        </div>
      </header>
      <main id="main-content" className="layout__main" tabIndex={-1}>
        {children}
      </main>
    </div>
  );
}
