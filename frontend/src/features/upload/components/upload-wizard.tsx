import { useEffect, useId, useMemo, useRef, useState } from "react";
import { Link, useSearchParams } from "react-router";
import { ApiError } from "@/api/errors";
import { ErrorMessage } from "@/components/error-message";
import { fileSize, fmt, formatDateTime } from "@/lib/format";
import { useAnalysis, useResult, useStartAnalysis } from "@/features/sessions";
import { useColumnTemplates } from "@/features/settings";
import {
  useResumedUpload,
  useUploadRecording,
  type PickedFile,
  type RecordingUpload,
} from "../api/upload";
import { initialMapping, proposalNote } from "../proposals";
import {
  analysedLocation,
  duplicateLocations,
  isPelvisLocation,
  PELVIS_LABEL,
  possibleConfigurations,
  recommendedConfiguration,
  tooFewSensors,
} from "@/lib/configurations";
import { CLINICAL_METHODS, methodLabel } from "@/lib/methods";
import { FilePicker } from "./file-picker";
import { LocationSelect } from "./location-select";
import { ProgressBar } from "./progress-bar";

const METHODS = CLINICAL_METHODS.map((value) => ({ value, label: methodLabel(value, "long") }));

/**
 * The last step once the analysis is done: where to see it, and whether freezing of gait was detected (a finding
 * the clinician should not first meet on the session page).
 */
function AnalysisDone({ analysisId, visitId }: { analysisId: string; visitId: string }) {
  const result = useResult(analysisId, true);
  const freezing = result.data?.freezing;
  const episodes = freezing?.n_episodes ?? 0;
  return (
    <>
      <p role="status">
        Analysis finished. <Link to={`/analyses/${analysisId}`}>Open the session</Link> ·{" "}
        <Link to={`/visits/${visitId}`}>Back to the visit</Link>
      </p>
      {freezing && episodes > 0 && (
        <p className="notice" role="note">
          <strong>Freezing of gait detected:</strong> {episodes} {episodes === 1 ? "episode" : "episodes"},{" "}
          {fmt(freezing.percent_time_frozen, 1)} % of the recording frozen.{" "}
          <Link to={`/analyses/${analysisId}`}>See the episodes in the session</Link>.
        </p>
      )}
      {freezing && episodes === 0 && <p className="muted">No freezing of gait detected.</p>}
    </>
  );
}

/**
 * The same bytes are already filed for another patient: who and which visit, and an explicit choice (it is
 * almost always a wrong file). Until "analyse it for them" is chosen, the analysis cannot start.
 */
function OtherPatientChoice({
  other,
  confirmed,
  onConfirm,
  onAnotherFile,
  locked,
}: {
  other: NonNullable<RecordingUpload["other_patient"]>;
  confirmed: boolean;
  onConfirm: (yes: boolean) => void;
  onAnotherFile: () => void;
  locked: boolean;
}) {
  const id = useId();
  return (
    <div className="notice notice--danger" role="alert" aria-labelledby={`${id}-title`}>
      <p id={`${id}-title`}>
        <strong>
          This file belongs to another patient: {other.patient_name} (MRN {other.patient_mrn}), visit of{" "}
          {formatDateTime(other.visit_at)}
          {other.condition ? ` · ${other.condition}` : ""}.
        </strong>
      </p>
      <p>
        The same bytes were uploaded for <Link to={`/visits/${other.visit_id}`}>that visit</Link> before; the
        recording stays with it and this visit gets none. It is almost always a wrong file: choose what to do.
      </p>
      <div className="toolbar">
        <button type="button" className="button button--primary" disabled={locked} onClick={onAnotherFile}>
          Choose another file
        </button>
        <label className="choice">
          <input
            type="checkbox"
            checked={confirmed}
            disabled={locked}
            onChange={(e) => onConfirm(e.target.checked)}
          />
          It is {other.patient_name}&apos;s recording: analyse it for them
        </label>
      </div>
    </div>
  );
}

/** Steps 2–5 of the wizard for an imported recording: its sensors' locations, the configuration, the analysis. */
export function SensorsStep({
  upload,
  visitId,
  onAnotherFile,
}: {
  upload: RecordingUpload;
  visitId: string;
  onAnotherFile: () => void;
}) {
  const id = useId();
  const recording = upload.recording;
  const [mapping, setMapping] = useState<Record<string, string | null>>(() => initialMapping(recording.sensors));
  const configs = useMemo(() => possibleConfigurations(Object.values(mapping)), [mapping]);
  const recommended = recommendedConfiguration(Object.values(mapping));
  const [chosen, setChosen] = useState<string | undefined>(undefined);
  const [method, setMethod] = useState<string>("best");
  const config = configs.find((c) => c.key === chosen) ?? recommended;
  const twice = duplicateLocations(mapping);
  // the pelvis paragraph only for a recording with a pelvis sensor (proposed, remembered, named or chosen)
  const hasPelvis = recording.sensors.some(
    (s) =>
      [s.proposed_location, s.remembered_location, s.name, mapping[s.name]].some((loc) => isPelvisLocation(loc)),
  );
  const start = useStartAnalysis(recording.id);
  const progress = useAnalysis(start.data?.id ?? upload.analysis?.id);
  const analysis = progress.data ?? start.data ?? upload.analysis ?? undefined;
  const other = upload.other_patient ?? null;
  const [confirmedOther, setConfirmedOther] = useState(false);
  const failed = analysis?.status === "failed";

  function submit() {
    if (!config) return;
    const body = {
      sensors: config.sensors,
      method,
      mapping: Object.fromEntries(
        Object.entries(mapping).map(([name, loc]) => [name, analysedLocation(loc)]),
      ),
      ...(config.thigh ? { thigh: config.thigh } : {}),
      visit_id: visitId,
      ...(other && confirmedOther ? { confirm_other_patient: true } : {}),
    };
    start.mutate(body);
  }

  // The button that was pressed goes away (Upload, then Start the analysis): the focus moves on to what it
  // produced, so keyboard and screen-reader users continue from there rather than from the top of the page.
  const importedRef = useRef<HTMLHeadingElement>(null);
  const analysisRef = useRef<HTMLHeadingElement>(null);
  useEffect(() => {
    importedRef.current?.focus();
  }, []);
  const started = start.data?.id;
  useEffect(() => {
    if (started !== undefined) analysisRef.current?.focus();
  }, [started]);

  // A failed analysis unlocks the choices again: retry with the same or another configuration.
  const locked = start.isPending || (analysis !== undefined && !failed);
  return (
    <>
      <section className="card" aria-labelledby={`${id}-rec`}>
        <h2 id={`${id}-rec`} ref={importedRef} tabIndex={-1}>
          2. Recording imported
        </h2>
        {upload.duplicate &&
          (other ? (
            <OtherPatientChoice
              other={other}
              confirmed={confirmedOther}
              onConfirm={setConfirmedOther}
              onAnotherFile={onAnotherFile}
              locked={locked}
            />
          ) : recording.visit_id === visitId ? (
            <p className="notice">These bytes were uploaded before: the existing recording is used.</p>
          ) : (
            <p className="notice">
              These bytes were uploaded before, for another visit: the existing recording is used and stays with{" "}
              <Link to={`/visits/${recording.visit_id}`}>that visit</Link>; this visit gets no recording of its own.
            </p>
          ))}
        <dl className="facts">
          <div>
            <dt>File</dt>
            <dd>{recording.filename}</dd>
          </div>
          <div>
            <dt>Format</dt>
            <dd>{recording.format}</dd>
          </div>
          <div>
            <dt>Duration</dt>
            <dd>{fmt(recording.duration_s, 1)} s</dd>
          </div>
          <div>
            <dt>Sample rate</dt>
            <dd>{fmt(recording.sample_rate_hz, 0)} Hz</dd>
          </div>
        </dl>
        {recording.warnings.length > 0 && (
          <div className="notice">
            <p>Import findings:</p>
            <ul>
              {recording.warnings.map((w) => (
                <li key={w}>{w}</li>
              ))}
            </ul>
          </div>
        )}
      </section>

      <section className="card" aria-labelledby={`${id}-sensors`}>
        <h2 id={`${id}-sensors`}>3. Sensors found — confirm their locations</h2>
        {recording.sensors.some((s) => s.device_id !== null) && (
          <p className="muted">
            Devices with a MAC or serial keep the location you confirm here: the next upload from them proposes it.
          </p>
        )}
        <div className="table-wrap">
          <table className="table">
            <thead>
              <tr>
                <th scope="col">Sensor</th>
                <th scope="col">Device</th>
                <th scope="col">Samples</th>
                <th scope="col">Location</th>
                <th scope="col">Proposed</th>
              </tr>
            </thead>
            <tbody>
              {recording.sensors.map((s, i) => (
                <tr key={s.name}>
                  <th scope="row">{s.name}</th>
                  <td>{s.device_id ?? "–"}</td>
                  <td>{s.n_samples}</td>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-loc-${String(i)}`}>
                      Location of {s.name}
                    </label>
                    <LocationSelect
                      id={`${id}-loc-${String(i)}`}
                      sensor={s}
                      value={mapping[s.name] ?? null}
                      disabled={locked}
                      onChange={(loc) => setMapping({ ...mapping, [s.name]: loc })}
                    />
                  </td>
                  <td>
                    {s.proposed_from === "remembered" ? (
                      <strong className="badge badge--ok">{proposalNote(s, recording.format)}</strong>
                    ) : (
                      <span className="muted">{proposalNote(s, recording.format) ?? "–"}</span>
                    )}
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
        {hasPelvis && (
          <p className="muted">
          {PELVIS_LABEL}: optional, one sensor. With both shanks and a thigh or both, recorded on one clock, its turning
          about the vertical says how far the leading hip is ahead at each heel strike, and the step lengths include
          it. It is not used with 2 sensors or with sensors started separately.
          </p>
        )}
        {twice.length > 0 && (
          <p className="field-error" role="alert">
            Each location can be given to one sensor only: {twice.join(", ")} is used twice.
          </p>
        )}
      </section>

      <section className="card" aria-labelledby={`${id}-config`}>
        <h2 id={`${id}-config`}>4. Configuration and method</h2>
        {configs.length === 0 ? (
          <p className="field-error" role="alert">
            {Object.keys(mapping).length < 2
              ? `${tooFewSensors(Object.keys(mapping).length)} Choose another file, or record again with both shanks.`
              : "No configuration is possible yet: in step 3, set one sensor to Left shank and another to Right shank."}
          </p>
        ) : (
          <fieldset className="choices" disabled={locked}>
            <legend>Sensor configuration</legend>
            {configs.map((c) => (
              <label key={c.key} className="choice">
                <input
                  type="radio"
                  name={`${id}-config`}
                  value={c.key}
                  checked={config?.key === c.key}
                  onChange={() => setChosen(c.key)}
                />
                {c.label}
                {recommended?.key === c.key && <strong className="badge badge--ok">recommended</strong>}
              </label>
            ))}
          </fieldset>
        )}
        <fieldset className="choices" disabled={locked}>
          <legend>Method</legend>
          {METHODS.map((m) => (
            <label key={m.value} className="choice">
              <input
                type="radio"
                name={`${id}-method`}
                value={m.value}
                checked={method === m.value}
                onChange={() => setMethod(m.value)}
              />
              {m.label}
            </label>
          ))}
        </fieldset>
        {start.isError && <ErrorMessage error={start.error} title="The analysis could not be started" />}
        {other && !confirmedOther && (analysis === undefined || failed) && (
          <p className="field-error">
            This recording is {other.patient_name}&apos;s: choose another file, or confirm above that it is theirs.
          </p>
        )}
        {(analysis === undefined || failed) && (
          <button
            type="button"
            className="button button--primary"
            disabled={!config || twice.length > 0 || start.isPending || (other !== null && !confirmedOther)}
            onClick={submit}
          >
            {start.isPending ? "Starting…" : failed ? "Retry the analysis" : "Start the analysis"}
          </button>
        )}
      </section>

      {analysis && (
        <section className="card" aria-labelledby={`${id}-analysis`}>
          <h2 id={`${id}-analysis`} ref={analysisRef} tabIndex={-1}>
            5. Analysis
          </h2>
          <ProgressBar label="Analysis" value={analysis.progress} detail={analysis.status} />
          {analysis.status === "done" && <AnalysisDone analysisId={analysis.id} visitId={visitId} />}
          {analysis.status === "failed" && (
            <>
              <ErrorMessage
                error={{ error: "analysis_failed", detail: analysis.error ?? "the analysis failed" }}
                title="The analysis failed"
              />
              <p>Change the sensors or the configuration above if needed and press “Retry the analysis”, or:</p>
              <p>
                <button type="button" className="button button--secondary" onClick={onAnotherFile}>
                  Choose another file
                </button>
              </p>
            </>
          )}
          {progress.isError && <ErrorMessage error={progress.error} title="Could not read the progress" />}
        </section>
      )}
    </>
  );
}

/** Upload wizard of a visit: files → upload (progress) → sensors and locations → configuration → analysis. */
/** The server did not recognise the file's columns: a column-mapping template (Settings) would read it. */
function needsColumnMapping(error: unknown): boolean {
  return error instanceof ApiError && error.code === "import_error" && error.detail.includes("unrecognised header");
}

export function UploadWizard({ visitId }: { visitId: string }) {
  const id = useId();
  const [files, setFiles] = useState<PickedFile[]>([]);
  const [uploaded, setUploaded] = useState(0);
  const upload = useUploadRecording(visitId, setUploaded);
  // The uploaded recording's id stays in the address, so a reload or Back/Forward returns to its sensors step.
  const [params, setParams] = useSearchParams();
  const resumeId = upload.data ? null : params.get("recording");
  const resumed = useResumedUpload(visitId, resumeId);
  const current = upload.data ?? resumed;
  const forget = () => {
    setFiles([]);
    setUploaded(0);
    upload.reset();
    if (params.has("recording")) setParams({}, { replace: true });
  };
  const templates = useColumnTemplates();
  const [templateId, setTemplateId] = useState("");
  const totalBytes = files.reduce((n, f) => n + f.file.size, 0);

  return (
    <div className="stack">
      <section className="card" aria-labelledby={`${id}-files`}>
        <h2 id={`${id}-files`}>1. Recording files</h2>
        <FilePicker
          disabled={upload.isPending || upload.isSuccess}
          onPick={(picked) => {
            forget();
            setFiles(picked);
          }}
        />
        {files.length > 0 && (
          <p>
            {files.length === 1
              ? `Selected: ${files[0]?.path ?? ""}`
              : `Selected ${String(files.length)} files (they are zipped in the browser before the upload)`}{" "}
            · {fileSize(totalBytes)}
          </p>
        )}
        {templates.data && templates.data.items.length > 0 && (
          <div className="field">
            <label htmlFor={`${id}-template`}>Column template (wide CSV files only)</label>
            <select
              id={`${id}-template`}
              value={templateId}
              disabled={upload.isPending || upload.isSuccess}
              onChange={(e) => setTemplateId(e.target.value)}
            >
              <option value="">none: recognise the format from the file</option>
              {templates.data.items.map((t) => (
                <option key={t.id} value={t.id}>
                  {t.name}
                </option>
              ))}
            </select>
          </div>
        )}
        {!upload.isSuccess && (
          <button
            type="button"
            className="button button--primary"
            disabled={files.length === 0 || upload.isPending}
            onClick={() =>
              upload.mutate(templateId ? { files, templateId } : { files }, {
                onSuccess: (out) => setParams({ recording: out.recording.id }, { replace: true }),
              })
            }
          >
            {upload.isPending ? "Uploading…" : "Upload"}
          </button>
        )}
        {(upload.isPending || upload.isSuccess) && <ProgressBar label="Upload" value={uploaded} />}
        {upload.isError && (
          <ErrorMessage
            error={upload.error}
            title="The recording could not be imported"
            hint={
              needsColumnMapping(upload.error) ? (
                <>
                  A CSV with a time column and one column per sensor axis can be read once its columns are named:{" "}
                  <Link to="/settings">save a column-mapping template in Settings</Link> (an admin does it once),
                  then choose it above and upload again.
                </>
              ) : undefined
            }
          />
        )}
      </section>
      {!upload.data && resumed && (
        <p className="notice" role="status">
          {resumed.recording.filename} is already uploaded to this visit: confirm its sensors below and start the
          analysis, or choose other files above.
        </p>
      )}
      {current && <SensorsStep key={current.recording.id} upload={current} visitId={visitId} onAnotherFile={forget} />}
    </div>
  );
}
