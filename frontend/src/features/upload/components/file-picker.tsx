import { useId, useState, type DragEvent } from "react";
import type { PickedFile } from "../api/upload";

/** Reads every file of a dropped folder (recursively) through the entries API. */
async function readEntry(entry: FileSystemEntry, out: PickedFile[]): Promise<void> {
  if (entry.isFile) {
    const file = await new Promise<File>((ok, fail) => {
      (entry as FileSystemFileEntry).file(ok, fail);
    });
    out.push({ path: entry.fullPath.replace(/^\//, ""), file });
    return;
  }
  if (entry.isDirectory) {
    const reader = (entry as FileSystemDirectoryEntry).createReader();
    for (;;) {
      const batch = await new Promise<FileSystemEntry[]>((ok, fail) => {
        reader.readEntries(ok, fail);
      });
      if (batch.length === 0) break;
      for (const child of batch) await readEntry(child, out);
    }
  }
}

async function fromDrop(event: DragEvent<HTMLElement>): Promise<PickedFile[]> {
  const items = [...event.dataTransfer.items];
  const entries = items.map((i) => i.webkitGetAsEntry()).filter((e): e is FileSystemEntry => e !== null);
  if (entries.length === 0) {
    return [...event.dataTransfer.files].map((file) => ({ path: file.name, file }));
  }
  const out: PickedFile[] = [];
  for (const entry of entries) await readEntry(entry, out);
  return out;
}

function fromInput(list: FileList | null): PickedFile[] {
  return [...(list ?? [])].map((file) => ({ path: file.webkitRelativePath || file.name, file }));
}

interface FilePickerProps {
  onPick: (files: PickedFile[]) => void;
  disabled?: boolean;
}

/** Drop zone plus two inputs: files (one or several, or a zip) and a whole folder. */
export function FilePicker({ onPick, disabled = false }: FilePickerProps) {
  const id = useId();
  const [over, setOver] = useState(false);
  return (
    // The drop zone only adds drag-and-drop for pointer users; the two labelled inputs inside it are the
    // keyboard- and screen-reader-accessible way to choose the same files.
    // eslint-disable-next-line jsx-a11y/no-static-element-interactions
    <div
      className={`dropzone${over ? " dropzone--over" : ""}`}
      onDragOver={(e) => {
        e.preventDefault();
        setOver(true);
      }}
      onDragLeave={() => setOver(false)}
      onDrop={(e) => {
        e.preventDefault();
        setOver(false);
        if (!disabled) void fromDrop(e).then(onPick);
      }}
    >
      <p className="dropzone__hint">
        Drop the recording here: one file (CSV, text, APDM .h5), a zip, or a folder of files.
      </p>
      <div className="dropzone__inputs">
        <div className="field">
          <label htmlFor={`${id}-files`}>Choose files or a zip</label>
          <input
            id={`${id}-files`}
            type="file"
            multiple
            disabled={disabled}
            accept=".csv,.txt,.tsv,.h5,.hdf5,.zip,.gz"
            onChange={(e) => onPick(fromInput(e.target.files))}
          />
        </div>
        <div className="field">
          <label htmlFor={`${id}-folder`}>Or choose a folder</label>
          <input
            id={`${id}-folder`}
            type="file"
            disabled={disabled}
            {...{ webkitdirectory: "", directory: "" }}
            onChange={(e) => onPick(fromInput(e.target.files))}
          />
        </div>
      </div>
    </div>
  );
}
