import { useContext, useEffect } from "react";
import { UNSAFE_DataRouterContext, useBlocker } from "react-router";

/**
 * Asks before the page is left while `when` holds (a secret shown once, or being made): a link inside the app
 * is held with a question and "Stay" / "Leave anyway"; a reload or closing the tab gets the browser's own
 * question. Outside a data router (component tests with a MemoryRouter) only the browser's question.
 */
export function LeaveGuard({ when, message }: { when: boolean; message: string }) {
  const dataRouter = useContext(UNSAFE_DataRouterContext);
  useEffect(() => {
    if (!when) return undefined;
    const ask = (event: BeforeUnloadEvent) => {
      event.preventDefault();
    };
    window.addEventListener("beforeunload", ask);
    return () => window.removeEventListener("beforeunload", ask);
  }, [when]);
  return dataRouter ? <BlockedLeave when={when} message={message} /> : null;
}

function BlockedLeave({ when, message }: { when: boolean; message: string }) {
  const blocker = useBlocker(when);
  if (blocker.state !== "blocked") return null;
  return (
    <div className="notice" role="alertdialog" aria-label="Leave this page?">
      <p>{message}</p>
      <div className="toolbar">
        <button type="button" className="button button--primary" onClick={() => blocker.reset()}>
          Stay
        </button>
        <button type="button" className="button button--secondary" onClick={() => blocker.proceed()}>
          Leave anyway
        </button>
      </div>
    </div>
  );
}
