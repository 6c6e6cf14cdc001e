import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { orNone } from "@/lib/format";
import { useHealth, type HealthOut } from "../api/get-health";
import "./health-panel.css";

const HEADING_ID = "system-status-heading";

function StatusBadge({ ok, children }: { ok: boolean; children: string }) {
  return <span className={`badge ${ok ? "badge--ok" : "badge--bad"}`}>{children}</span>;
}

function HealthDetails({ health }: { health: HealthOut }) {
  const { database } = health;
  const upToDate =
    database.migration_head !== null && database.migration_head === database.migration_current;
  return (
    <dl className="health-panel__list">
      <div>
        <dt>Overall</dt>
        <dd>
          <StatusBadge ok={health.status === "ok"}>{health.status}</StatusBadge>
        </dd>
      </div>
      <div>
        <dt>Version</dt>
        <dd>
          <code>{health.version}</code>
        </dd>
      </div>
      <div>
        <dt>Database</dt>
        <dd>
          <StatusBadge ok={database.reachable}>{database.reachable ? "up" : "down"}</StatusBadge>
        </dd>
      </div>
      <div>
        <dt>Migration head</dt>
        <dd>
          <code>{orNone(database.migration_head)}</code>
        </dd>
      </div>
      <div>
        <dt>Current migration</dt>
        <dd>
          <code>{orNone(database.migration_current)}</code>
          {database.reachable && !upToDate && (
            <span className="health-panel__note"> (not at head)</span>
          )}
        </dd>
      </div>
    </dl>
  );
}

/** "System status" panel: GET /api/health via TanStack Query. */
export function HealthPanel() {
  const { data, error, isPending, isError, isFetching, refetch } = useHealth();

  const retry = () => void refetch();

  return (
    <section className="card health-panel" aria-labelledby={HEADING_ID} aria-busy={isFetching}>
      <div className="health-panel__header">
        <h2 id={HEADING_ID}>System status</h2>
        {!isPending && (
          <button type="button" className="button button--secondary" onClick={retry} disabled={isFetching}>
            {isFetching ? "Refreshing…" : "Refresh"}
          </button>
        )}
      </div>
      {isPending ? (
        <Spinner label="Checking system status…" />
      ) : isError ? (
        <ErrorMessage error={error} title="System status is unavailable" />
      ) : (
        <HealthDetails health={data} />
      )}
    </section>
  );
}
