import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { useColumnTemplates, useCreateTemplate, useDeleteTemplate } from "../api/settings";
import { mappingSummary, parseMappingJson, starterMapping } from "../mapping";

const STARTER = JSON.stringify(starterMapping(), null, 2);

/** Named column mappings for wide CSVs: everyone sees the list; an admin (`canEdit`) creates and deletes them. */
export function ColumnTemplates({ canEdit }: { canEdit: boolean }) {
  const id = useId();
  const templates = useColumnTemplates();
  const create = useCreateTemplate();
  const remove = useDeleteTemplate();
  const [name, setName] = useState("");
  const [json, setJson] = useState(STARTER);
  const [jsonError, setJsonError] = useState<string | null>(null);

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const parsed = parseMappingJson(json);
    if (!parsed.ok) {
      setJsonError(parsed.error);
      return;
    }
    setJsonError(null);
    create.mutate(
      { name: name.trim(), mapping: parsed.value },
      {
        onSuccess: () => {
          setName("");
          setJson(STARTER);
        },
      },
    );
  }

  return (
    <section className="card" aria-labelledby={`${id}-title`}>
      <h2 id={`${id}-title`}>Column-mapping templates</h2>
      <p className="muted">
        For wide CSV files (one time column, one column per axis per sensor): map the columns once, save the
        mapping under a name, and choose it in the upload wizard.
      </p>
      {templates.isPending && <Spinner label="Loading the templates…" />}
      {templates.isError && <ErrorMessage error={templates.error} title="Could not load the templates" />}
      {templates.data &&
        (templates.data.items.length === 0 ? (
          <p>No templates yet.</p>
        ) : (
          <ul className="plain-list">
            {templates.data.items.map((t) => (
              <li key={t.id} className="toolbar">
                <span>
                  <strong>{t.name}</strong> <span className="muted">{mappingSummary(t.mapping)}</span>
                </span>
                {canEdit && (
                  <button
                    type="button"
                    className="button button--secondary"
                    disabled={remove.isPending}
                    onClick={() => remove.mutate(t.id)}
                  >
                    Delete <span className="visually-hidden">{t.name}</span>
                  </button>
                )}
              </li>
            ))}
          </ul>
        ))}
      {remove.isError && <ErrorMessage error={remove.error} title="Could not delete the template" />}
      {canEdit && (
        <form className="form" onSubmit={submit} aria-label="New column template">
          <div className="field">
            <label htmlFor={`${id}-name`}>Template name</label>
            <input id={`${id}-name`} required maxLength={100} value={name} onChange={(e) => setName(e.target.value)} />
          </div>
          <div className="field field--wide">
            <label htmlFor={`${id}-json`}>Mapping (JSON)</label>
            <p className="muted" id={`${id}-json-help`}>
              time_column, time_unit (s, ms or us), delimiter, and columns: each with column (its header), location,
              quantity (acc or gyr), axis (x, y or z) and unit (acc: g or mps2; gyr: dps or radps). Every location
              needs all six columns.
            </p>
            <textarea
              id={`${id}-json`}
              aria-describedby={`${id}-json-help`}
              rows={14}
              spellCheck={false}
              value={json}
              onChange={(e) => setJson(e.target.value)}
            />
            {jsonError && (
              <p className="field-error" role="alert">
                {jsonError}
              </p>
            )}
          </div>
          <button type="submit" className="button button--primary" disabled={name.trim() === "" || create.isPending}>
            {create.isPending ? "Saving…" : "Save the template"}
          </button>
        </form>
      )}
      {create.isError && <ErrorMessage error={create.error} title="The template was not saved" />}
    </section>
  );
}
