import { useId, useState } from "react";
import { KNOWN_LOCATIONS, locationLabel, starterMapping, type MappingColumn } from "../mapping";
import {
  DELIMITERS,
  draftLocations,
  guessColumns,
  guessTimeColumn,
  parseSample,
  UNIT_LABELS,
  UNITS,
  type Sample,
  type TemplateDraft,
} from "../template-form";

export function starterDraft(): TemplateDraft {
  const { time_column, time_unit, delimiter, columns } = starterMapping();
  return { time_column, time_unit, delimiter, columns, optional_locations: [] };
}

/** The first rows of the sample, as the file has them (what the columns below are read from). */
function SamplePreview({ name, sample }: { name: string; sample: Sample }) {
  return (
    <div className="table-wrap">
      <table className="table table--compact">
        <caption>
          First rows of {name} ({String(sample.header.length)} columns)
        </caption>
        <thead>
          <tr>
            {sample.header.map((h, i) => (
              <th key={`${h}-${String(i)}`} scope="col">
                {h}
              </th>
            ))}
          </tr>
        </thead>
        <tbody>
          {sample.rows.map((row, r) => (
            <tr key={r}>
              {sample.header.map((_, c) => (
                <td key={c}>{row[c] ?? ""}</td>
              ))}
            </tr>
          ))}
        </tbody>
      </table>
    </div>
  );
}

/**
 * The mapping of a wide CSV as a form: the time column, and one row per data column (column → sensor, axis,
 * unit), optional sensors; a sample file previews its first rows and fills the rows from its header.
 */
export function TemplateEditor({ draft, onChange }: { draft: TemplateDraft; onChange: (d: TemplateDraft) => void }) {
  const id = useId();
  const [sample, setSample] = useState<{ name: string; sample: Sample } | null>(null);
  const [sampleError, setSampleError] = useState<string | null>(null);
  const header = sample?.sample.header;
  const setColumn = (i: number, change: Partial<MappingColumn>) => {
    const columns = draft.columns.map((c, k) => {
      if (k !== i) return c;
      const next = { ...c, ...change };
      // a unit of the other quantity is not allowed: take the new quantity's first one
      if (!(UNITS[next.quantity] as readonly string[]).includes(next.unit)) next.unit = UNITS[next.quantity][0];
      return next;
    });
    onChange({ ...draft, columns });
  };

  async function pick(file: File | undefined) {
    setSampleError(null);
    if (!file) return;
    const text = await file.slice(0, 64 * 1024).text();
    const parsed = parseSample(text);
    if (parsed.header.length < 2 || parsed.rows.length === 0) {
      setSample(null);
      setSampleError(`${file.name}: no header line and data rows found (a wide CSV, not compressed, is expected).`);
      return;
    }
    setSample({ name: file.name, sample: parsed });
    const guessed = guessColumns(parsed.header);
    onChange({
      ...draft,
      delimiter: parsed.delimiter,
      time_column: guessTimeColumn(parsed.header),
      columns: guessed.length > 0 ? guessed : draft.columns,
    });
  }

  const locations = draftLocations(draft.columns);
  return (
    <div className="stack">
      <div className="field">
        <label htmlFor={`${id}-sample`}>Sample file (optional: fills the columns from its header)</label>
        <input id={`${id}-sample`} type="file" accept=".csv,.txt,.tsv,text/csv,text/plain" onChange={(e) => void pick(e.target.files?.[0])} />
        {sampleError && (
          <p className="field-error" role="alert">
            {sampleError}
          </p>
        )}
      </div>
      {sample && <SamplePreview name={sample.name} sample={sample.sample} />}
      <div className="form-grid">
        <div className="field">
          <label htmlFor={`${id}-time`}>Time column</label>
          {header ? (
            <select id={`${id}-time`} value={draft.time_column} onChange={(e) => onChange({ ...draft, time_column: e.target.value })}>
              {header.map((h) => (
                <option key={h} value={h}>
                  {h}
                </option>
              ))}
            </select>
          ) : (
            <input id={`${id}-time`} value={draft.time_column} onChange={(e) => onChange({ ...draft, time_column: e.target.value })} />
          )}
        </div>
        <div className="field">
          <label htmlFor={`${id}-unit`}>Time unit</label>
          <select
            id={`${id}-unit`}
            value={draft.time_unit}
            onChange={(e) => onChange({ ...draft, time_unit: e.target.value as TemplateDraft["time_unit"] })}
          >
            <option value="s">seconds</option>
            <option value="ms">milliseconds</option>
            <option value="us">microseconds</option>
          </select>
        </div>
        <div className="field">
          <label htmlFor={`${id}-delimiter`}>Delimiter</label>
          <select id={`${id}-delimiter`} value={draft.delimiter} onChange={(e) => onChange({ ...draft, delimiter: e.target.value })}>
            {DELIMITERS.map((d) => (
              <option key={d.label} value={d.value}>
                {d.label}
              </option>
            ))}
          </select>
        </div>
      </div>
      <div className="table-wrap">
        <table className="table table--compact">
          <caption>Columns: each sensor needs its accelerometer and gyroscope x, y and z</caption>
          <thead>
            <tr>
              <th scope="col">Column</th>
              <th scope="col">Sensor</th>
              <th scope="col">Quantity</th>
              <th scope="col">Axis</th>
              <th scope="col">Unit</th>
              <th scope="col">
                <span className="visually-hidden">Remove</span>
              </th>
            </tr>
          </thead>
          <tbody>
            {draft.columns.map((c, i) => {
              const row = String(i + 1);
              return (
                <tr key={i}>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-col-${row}`}>
                      Column of row {row}
                    </label>
                    {header ? (
                      <select id={`${id}-col-${row}`} value={c.column} onChange={(e) => setColumn(i, { column: e.target.value })}>
                        {!header.includes(c.column) && <option value={c.column}>{c.column || "choose…"}</option>}
                        {header.map((h) => (
                          <option key={h} value={h}>
                            {h}
                          </option>
                        ))}
                      </select>
                    ) : (
                      <input id={`${id}-col-${row}`} value={c.column} onChange={(e) => setColumn(i, { column: e.target.value })} />
                    )}
                  </td>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-loc-${row}`}>
                      Sensor of row {row}
                    </label>
                    <select id={`${id}-loc-${row}`} value={c.location} onChange={(e) => setColumn(i, { location: e.target.value })}>
                      <option value="">choose…</option>
                      {KNOWN_LOCATIONS.map((loc) => (
                        <option key={loc} value={loc}>
                          {locationLabel(loc)}
                        </option>
                      ))}
                    </select>
                  </td>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-q-${row}`}>
                      Quantity of row {row}
                    </label>
                    <select
                      id={`${id}-q-${row}`}
                      value={c.quantity}
                      onChange={(e) => setColumn(i, { quantity: e.target.value as MappingColumn["quantity"] })}
                    >
                      <option value="acc">accelerometer</option>
                      <option value="gyr">gyroscope</option>
                    </select>
                  </td>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-axis-${row}`}>
                      Axis of row {row}
                    </label>
                    <select
                      id={`${id}-axis-${row}`}
                      value={c.axis}
                      onChange={(e) => setColumn(i, { axis: e.target.value as MappingColumn["axis"] })}
                    >
                      <option value="x">x</option>
                      <option value="y">y</option>
                      <option value="z">z</option>
                    </select>
                  </td>
                  <td>
                    <label className="visually-hidden" htmlFor={`${id}-unit-${row}`}>
                      Unit of row {row}
                    </label>
                    <select id={`${id}-unit-${row}`} value={c.unit} onChange={(e) => setColumn(i, { unit: e.target.value })}>
                      {UNITS[c.quantity].map((u) => (
                        <option key={u} value={u}>
                          {UNIT_LABELS[u] ?? u}
                        </option>
                      ))}
                    </select>
                  </td>
                  <td>
                    <button
                      type="button"
                      className="button button--secondary"
                      onClick={() => onChange({ ...draft, columns: draft.columns.filter((_, k) => k !== i) })}
                    >
                      Remove <span className="visually-hidden">row {row}</span>
                    </button>
                  </td>
                </tr>
              );
            })}
          </tbody>
        </table>
      </div>
      <p>
        <button
          type="button"
          className="button button--secondary"
          onClick={() =>
            onChange({
              ...draft,
              columns: [...draft.columns, { column: header?.[0] ?? "", location: "", quantity: "acc", axis: "x", unit: "mps2" }],
            })
          }
        >
          Add a column
        </button>
      </p>
      {locations.length > 1 && (
        <fieldset className="choices">
          <legend>Optional sensors (a file may lack all six of their columns)</legend>
          {locations.map((loc) => (
            <label key={loc} className="choice">
              <input
                type="checkbox"
                checked={draft.optional_locations.includes(loc)}
                onChange={(e) =>
                  onChange({
                    ...draft,
                    optional_locations: e.target.checked
                      ? [...draft.optional_locations, loc]
                      : draft.optional_locations.filter((l) => l !== loc),
                  })
                }
              />
              {locationLabel(loc)}
            </label>
          ))}
        </fieldset>
      )}
    </div>
  );
}
