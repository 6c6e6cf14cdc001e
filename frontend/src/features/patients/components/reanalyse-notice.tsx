import type { ReactNode } from "react";
import { ErrorMessage } from "@/components/error-message";
import { useMe } from "@/features/auth";
import { useQueuedProgress, useReanalyzePatient } from "../api/patients";

/**
 * A notice that offers to analyse the patient's recordings again (`POST /patients/{id}/reanalyze`: a new
 * analysis of each recording in every configuration it has a finished one in; the old results stay). Shared by
 * the offer after a body-size edit and the notice after a software upgrade; `why` says why, `queuedWith` what the
 * new analyses use ("with the new body size"). Viewers, who cannot queue analyses, see the reason only.
 */
export function ReanalyseNotice({
  patientId,
  why,
  question,
  queuedWith,
  nothingToRepeat,
  onDone,
}: {
  patientId: string;
  why: ReactNode;
  /** Asked before the button, e.g. "Analyse their recordings again with the new ones?" */
  question?: string;
  queuedWith: string;
  nothingToRepeat: string;
  onDone: () => void;
}) {
  const me = useMe();
  const canQueue = me.data !== undefined && me.data.role !== "viewer";
  const reanalyze = useReanalyzePatient(patientId);
  const queued = reanalyze.data?.items.length;
  return (
    <div className="notice" role="status">
      {queued === undefined ? (
        <>
          <p>
            {why}
            {canQueue && question ? ` ${question} (The earlier results are kept.)` : ""}
          </p>
          {canQueue && (
            <div className="toolbar">
              <button
                type="button"
                className="button button--primary"
                disabled={reanalyze.isPending}
                onClick={() => reanalyze.mutate()}
              >
                {reanalyze.isPending ? "Queuing…" : "Re-analyse the visits"}
              </button>
              <button type="button" className="button button--secondary" onClick={onDone}>
                Not now
              </button>
            </div>
          )}
        </>
      ) : (
        <p>
          {queued === 0 ? (
            nothingToRepeat
          ) : (
            <QueuedProgress patientId={patientId} ids={(reanalyze.data?.items ?? []).map((a) => a.id)} queuedWith={queuedWith} />
          )}{" "}
          <button type="button" className="button button--secondary" onClick={onDone}>
            Close
          </button>
        </p>
      )}
      {reanalyze.isError && <ErrorMessage error={reanalyze.error} title="The re-analysis could not be queued" />}
    </div>
  );
}

/** "4 analyses queued with the new body size: 1 of 4 finished so far", with a progress bar, until all are. */
function QueuedProgress({ patientId, ids, queuedWith }: { patientId: string; ids: readonly string[]; queuedWith: string }) {
  const { done, failed, total } = useQueuedProgress(patientId, ids);
  const analyses = `${String(total)} ${total === 1 ? "analysis" : "analyses"}`;
  const failures = failed > 0 ? ` (${String(failed)} failed: see the visits)` : "";
  if (done + failed === total) return <>{`${analyses} ${queuedWith} finished${failures}; the trends show them.`}</>;
  return (
    <>
      {`${analyses} queued ${queuedWith}: ${String(done + failed)} of ${String(total)} finished so far${failures}; the trends update as they finish.`}{" "}
      <progress max={total} value={done + failed} aria-label="Re-analyses finished" />
    </>
  );
}

/** After a change of height or segment lengths: every earlier step length was computed with the old ones. */
export function ReanalyseOffer({ patientId, onDone }: { patientId: string; onDone: () => void }) {
  return (
    <ReanalyseNotice
      patientId={patientId}
      why="The height or a segment length changed: the step lengths of this patient's earlier visits were computed with the old values."
      question="Analyse their recordings again with the new ones?"
      queuedWith="with the new body size"
      nothingToRepeat="No finished analysis to repeat: new analyses use the new values."
      onDone={onDone}
    />
  );
}

/**
 * After a software upgrade: `count` of the trend visits (`TrendsOut.visits_on_older_version`) were analysed with
 * an earlier step-length estimation, so a change between them and newer visits carries the real-walking error and
 * cannot be called real until they are re-analysed.
 */
export function OlderVersionNotice({
  patientId,
  count,
  currentVersion,
  onDone,
}: {
  patientId: string;
  count: number;
  currentVersion: string;
  onDone: () => void;
}) {
  const visits = count === 1 ? "1 visit was" : `${String(count)} visits were`;
  const their = count === 1 ? "its changes" : "their changes";
  const it = count === 1 ? "it is" : "they are";
  return (
    <ReanalyseNotice
      patientId={patientId}
      why={`${visits} analysed with an earlier version of the step-length estimation; ${their} cannot be compared with newer visits until ${it} re-analysed.`}
      question={`Analyse the recordings again with the current version (${currentVersion})?`}
      queuedWith="with the current version"
      nothingToRepeat="No finished analysis to repeat."
      onDone={onDone}
    />
  );
}
