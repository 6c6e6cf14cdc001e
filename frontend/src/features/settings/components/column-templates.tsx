import { useId, useState, type SyntheticEvent } from "react";
import { ErrorMessage } from "@/components/error-message";
import { Spinner } from "@/components/spinner";
import { useColumnTemplates, useCreateTemplate, useDeleteTemplate } from "../api/settings";
import { mappingSummary } from "../mapping";
import { draftProblem, draftToMapping } from "../template-form";
import { starterDraft, TemplateEditor } from "./template-editor";

/** Named column mappings for wide CSVs: everyone sees the list; an admin (`canEdit`) creates and deletes them. */
export function ColumnTemplates({ canEdit }: { canEdit: boolean }) {
  const id = useId();
  const templates = useColumnTemplates();
  const create = useCreateTemplate();
  const remove = useDeleteTemplate();
  const [name, setName] = useState("");
  const [draft, setDraft] = useState(starterDraft);
  const [problem, setProblem] = useState<string | null>(null);
  // a new editor (and its sample) after each saved template
  const [editorKey, setEditorKey] = useState(0);

  function submit(event: SyntheticEvent<HTMLFormElement>) {
    event.preventDefault();
    const missing = draftProblem(draft);
    setProblem(missing);
    if (missing) return;
    create.mutate(
      { name: name.trim(), mapping: draftToMapping(draft) },
      {
        onSuccess: () => {
          setName("");
          setDraft(starterDraft());
          setEditorKey((k) => k + 1);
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
          <TemplateEditor key={editorKey} draft={draft} onChange={setDraft} />
          {problem && (
            <p className="field-error" role="alert">
              {problem}
            </p>
          )}
          <button type="submit" className="button button--primary" disabled={name.trim() === "" || create.isPending}>
            {create.isPending ? "Saving…" : "Save the template"}
          </button>
        </form>
      )}
      {create.isError && <ErrorMessage error={create.error} title="The template was not saved" />}
    </section>
  );
}
