import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { CLINICAL_METHODS, isResearchMethod, methodLabel } from "@/lib/methods";
import { usePutTrendSettings, useTrendSettings, type TrendSettings } from "../api/trends";

const SENSORS = [
  { value: "", label: "The most sensors each visit was analysed with (recommended)" },
  { value: "4", label: "4 sensors: both shanks and both thighs" },
  { value: "3", label: "3 sensors: both shanks and one thigh" },
  { value: "2", label: "2 sensors: both shanks" },
] as const;

/**
 * The methods offered for trends: the clinic's two, not the research baselines (complementary filter, gyroscope
 * integration), which exist to measure the estimator against and are less accurate. A baseline saved earlier
 * (or through the API) stays listed, labelled as a research comparison, so saving the form does not change it
 * unnoticed.
 */
export function trendMethodOptions(saved: string): { value: string; label: string }[] {
  const offered: string[] = [...CLINICAL_METHODS];
  if (!offered.includes(saved)) offered.push(saved);
  return offered.map((value) => ({ value, label: methodLabel(value, "long") }));
}

function TrendSettingsForm({ saved, canEdit }: { saved: TrendSettings; canEdit: boolean }) {
  const id = useId();
  const put = usePutTrendSettings();
  const [sensors, setSensors] = useState(saved.trend_sensors === null ? "" : String(saved.trend_sensors));
  const [method, setMethod] = useState(saved.trend_method);
  const [minSteps, setMinSteps] = useState(String(saved.min_steps_for_mean));
  const steps = Number(minSteps);
  const valid = Number.isInteger(steps) && steps >= 1 && steps <= 10000;

  function save(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    if (!valid) return;
    put.mutate({ trend_sensors: sensors === "" ? null : Number(sensors), trend_method: method, min_steps_for_mean: steps });
  }

  return (
    <form className="form" onSubmit={save} aria-describedby={`${id}-help`}>
      <p id={`${id}-help`} className="muted">
        Trends, reports and FHIR exports show one analysis per visit: this configuration and method. Other analyses
        of a recording stay on its session&apos;s comparison panel. A visit whose means rest on fewer steps than the
        minimum is marked unreliable and not compared with others.
      </p>
      <label htmlFor={`${id}-sensors`}>Sensor configuration</label>
      <select id={`${id}-sensors`} value={sensors} disabled={!canEdit} onChange={(e) => setSensors(e.target.value)}>
        {SENSORS.map((s) => (
          <option key={s.value} value={s.value}>
            {s.label}
          </option>
        ))}
      </select>
      <label htmlFor={`${id}-method`}>Method</label>
      <select id={`${id}-method`} value={method} disabled={!canEdit} onChange={(e) => setMethod(e.target.value)}>
        {trendMethodOptions(saved.trend_method).map((m) => (
          <option key={m.value} value={m.value}>
            {m.label}
          </option>
        ))}
      </select>
      {isResearchMethod(method) && (
        <p className="notice" role="note">
          {methodLabel(method, "long")}: trends and reports of patients should use GaitLab&apos;s improved estimator
          or the paper&apos;s method.
        </p>
      )}
      <label htmlFor={`${id}-min`}>Minimum of steps behind a reliable mean</label>
      <input
        id={`${id}-min`}
        type="number"
        min={1}
        max={10000}
        step={1}
        value={minSteps}
        disabled={!canEdit}
        aria-invalid={!valid}
        onChange={(e) => setMinSteps(e.target.value)}
      />
      {canEdit && (
        <button type="submit" className="button button--primary" disabled={!valid || put.isPending}>
          Save what trends and reports show
        </button>
      )}
      {put.isSuccess && <p role="status">Saved: trends and reports now follow it.</p>}
      {put.isError && <ErrorMessage error={put.error} title="Could not save" />}
    </form>
  );
}

/** The clinic's choice of analyses for trends and reports (an admin changes it, everyone sees it). */
export function TrendSettingsCard({ canEdit }: { canEdit: boolean }) {
  const id = useId();
  const settings = useTrendSettings();
  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Trends and reports</h2>
      {settings.isPending && <Spinner label="Loading…" />}
      {settings.isError && <ErrorMessage error={settings.error} title="Could not load the trend settings" />}
      {settings.data &&
        (canEdit ? (
          <TrendSettingsForm saved={settings.data} canEdit />
        ) : (
          <p data-testid="trend-settings">
            Trends, reports and FHIR exports show{" "}
            {SENSORS.find((s) => s.value === String(settings.data.trend_sensors ?? ""))?.label.toLowerCase() ??
              `${String(settings.data.trend_sensors)} sensors`}
            , with the {methodLabel(settings.data.trend_method)}
            ; a visit with fewer than {settings.data.min_steps_for_mean} steps in its means is marked unreliable.
          </p>
        ))}
    </section>
  );
}
