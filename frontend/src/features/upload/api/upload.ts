import { zipSync } from "fflate";
import { useMutation } from "@tanstack/react-query";
import { csrfToken, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";
import { apiPath } from "@/api/paths";
import { useRecording, useRecordingAnalyses } from "@/features/sessions";
import { uploadQuery } from "./upload-query";
import { gunzipCapped, MAX_DECOMPRESSED_BYTES, mb } from "./gunzip";

export type RecordingUpload = Schemas["RecordingUploadOut"];
export type Recording = Schemas["RecordingOut"];
export type Analysis = Schemas["AnalysisOut"];

export interface PickedFile {
  /** Path inside the folder or drop (or just the name). */
  path: string;
  file: File;
}

const GZIP = /\.gz$/i;

/**
 * One upload body: a single file as it is; several files (or a folder) zipped in the browser. The server
 * refuses archives inside a zip, so gzip-compressed files (a Physilog export kept as `LS.csv.gz`, …) are
 * unpacked into the zip under their name without `.gz`, and a zip picked together with other files is refused
 * here with what to do instead. Two picked files that would share a name in the zip are refused, and the
 * content is kept within `limitBytes` (the server's decompression limit) while unpacking (see `gunzipCapped`).
 */
export async function prepareUpload(
  files: PickedFile[],
  limitBytes = MAX_DECOMPRESSED_BYTES,
): Promise<{ name: string; body: Blob }> {
  const [first] = files;
  if (!first) throw new Error("Choose a file, a zip or a folder first.");
  if (files.length === 1) return { name: first.file.name, body: first.file };
  const zips = files.filter(({ path }) => /\.zip$/i.test(path)).map(({ path }) => path);
  if (zips.length > 0) {
    throw new Error(`${zips.join(", ")}: a zip cannot be uploaded together with other files; upload the zip on its own.`);
  }
  const entries: Record<string, Uint8Array> = {};
  const sources: Record<string, string> = {};
  let totalBytes = 0;
  for (const { path, file } of files) {
    const entry = path.replace(GZIP, "");
    const earlier = sources[entry];
    if (earlier !== undefined) {
      throw new Error(`${earlier} and ${path} would both be sent as ${entry}; pick only one of them.`);
    }
    sources[entry] = path;
    const bytes = new Uint8Array(await file.arrayBuffer());
    const content = GZIP.test(path) ? await gunzipCapped(bytes, limitBytes - totalBytes, path, limitBytes) : bytes;
    totalBytes += content.length;
    if (totalBytes > limitBytes) {
      throw new Error(`${path}: the files together are over the limit of ${mb(limitBytes)}; upload fewer at a time.`);
    }
    entries[entry] = content;
  }
  const zipped = zipSync(entries, { level: 6 });
  return { name: zipName(files.map(({ path }) => path)), body: new Blob([zipped]) };
}

/**
 * The name of the zip several picked files are sent as (the recording's name on the visit and session pages):
 * a folder's name; else the files' common prefix (MetaBase streams of one session); else their names joined
 * ("LF+LS+RS"), or the first one's and how many more when that is long.
 */
export function zipName(paths: readonly string[]): string {
  const [first] = paths;
  if (first === undefined) return "recording.zip";
  const folder = first.includes("/") ? first.split("/")[0] : undefined;
  if (folder) return `${folder}.zip`;
  const stems = paths.map((p) => p.replace(/\.(csv|txt|tsv|h5|hdf5)(\.gz)?$/i, "").replace(GZIP, ""));
  let prefix = stems[0] ?? "";
  for (const stem of stems) while (!stem.startsWith(prefix)) prefix = prefix.slice(0, -1);
  prefix = prefix.replace(/[\s_.+-]+$/, "");
  const joined = stems.join("+");
  const name = prefix.length >= 3 ? prefix : joined.length <= 60 ? joined : `${stems[0] ?? ""}+${String(stems.length - 1)}-more`;
  return `${name.replace(/[^\w.+-]/g, "_")}.zip`;
}

/**
 * POST the raw bytes to /visits/{id}/recordings with XMLHttpRequest, which reports upload progress
 * (fetch does not). Errors become ApiError with the API's `detail` unchanged.
 */
export function uploadRecording(
  visitId: string,
  name: string,
  body: Blob,
  onProgress: (fraction: number) => void,
  templateId?: string,
): Promise<RecordingUpload> {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    const url = apiPath(
      "/api/v1/visits/{visit_id}/recordings",
      { path: { visit_id: visitId }, query: uploadQuery(name, templateId) },
      "post",
    );
    xhr.open("POST", url);
    xhr.setRequestHeader("Content-Type", "application/octet-stream");
    xhr.setRequestHeader("Accept", "application/json");
    xhr.setRequestHeader("X-CSRF-Token", csrfToken());
    xhr.upload.onprogress = (event) => {
      if (event.lengthComputable && event.total > 0) onProgress(event.loaded / event.total);
    };
    xhr.onerror = () => reject(new TypeError("network error during the upload"));
    xhr.onload = () => {
      let parsed: unknown = xhr.responseText;
      try {
        parsed = JSON.parse(xhr.responseText);
      } catch {
        // not JSON: keep the text
      }
      if (xhr.status >= 200 && xhr.status < 300) {
        onProgress(1);
        resolve(parsed as RecordingUpload);
      } else {
        reject(ApiError.fromResponse(new Response(null, { status: xhr.status, statusText: xhr.statusText }), parsed));
      }
    };
    xhr.send(body);
  });
}

export function useUploadRecording(visitId: string, onProgress: (fraction: number) => void) {
  return useMutation({
    mutationFn: async ({ files, templateId }: { files: PickedFile[]; templateId?: string }) => {
      const { name, body } = await prepareUpload(files);
      return uploadRecording(visitId, name, body, onProgress, templateId);
    },
  });
}

/**
 * The wizard's upload read back after a reload (`?recording=` in its address): the recording, and its newest
 * analysis if one was started; undefined until both are known, or when the recording is not this visit's.
 * The analyses are read once (the wizard polls the analysis itself).
 */
export function useResumedUpload(visitId: string, recordingId: string | null) {
  const recording = useRecording(recordingId ?? undefined);
  const analyses = useRecordingAnalyses(recordingId ?? undefined, { poll: false });
  if (recordingId === null || recording.data === undefined || analyses.data === undefined) return undefined;
  if (recording.data.visit_id !== visitId) return undefined;
  const resumed: RecordingUpload = {
    recording: recording.data,
    analysis: analyses.data.items[0] ?? null,
    duplicate: false,
    other_patient: null,
  };
  return resumed;
}
