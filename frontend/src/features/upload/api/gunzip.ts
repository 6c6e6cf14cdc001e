import { Gunzip } from "fflate";

/**
 * The server's default `max_decompressed_bytes` (backend/gaitlab/config.py, GAITLAB_MAX_DECOMPRESSED_BYTES):
 * the largest content of a compressed upload once decompressed, all files together. The API does not serve
 * it; a clinic that raises it on the server can still upload a larger recording as one zip.
 */
export const MAX_DECOMPRESSED_BYTES = 200 * 1024 * 1024;

/** Input pushed to the decompressor at a time: one push outputs at most ~66 MB (deflate expands ≤ 1032-fold). */
const CHUNK_BYTES = 64 * 1024;
/** Input between yields to the event loop, so that a large file does not freeze the page. */
const YIELD_EVERY_BYTES = 1024 * 1024;

export class GunzipError extends Error {}

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    table[n] = c >>> 0;
  }
  return table;
})();

function crc32(crc: number, bytes: Uint8Array): number {
  let c = ~crc;
  for (const byte of bytes) c = (CRC_TABLE[(c ^ byte) & 0xff] ?? 0) ^ (c >>> 8);
  return ~c >>> 0;
}

function u32le(bytes: Uint8Array, at: number): number {
  const byte = (i: number) => bytes[at + i] ?? 0;
  return (byte(0) | (byte(1) << 8) | (byte(2) << 16) | (byte(3) << 24)) >>> 0;
}

/** Bytes as MB for messages (one decimal below 10 MB). */
export const mb = (n: number) => {
  const value = n / (1024 * 1024);
  return `${value < 10 ? Math.round(value * 10) / 10 : Math.round(value)} MB`;
};

/**
 * Decompress a gzip file (every member of a concatenated one, as Python's gzip does) without letting it
 * grow past `budgetBytes`: the last member's size field is checked first, then the bytes are counted while
 * decompressing in small chunks, so a bomb or a size field that lies is refused before it takes the memory.
 * Each member's CRC-32 and length are checked against its trailer.
 *
 * @param bytes the .gz file
 * @param budgetBytes how much decompressed content this file may still add (the limit minus the other files)
 * @param name the file's name, for the messages
 * @param limitBytes the limit for all files together, for the message
 * @throws GunzipError not gzip, damaged (CRC or length mismatch, truncated), or over the budget
 */
export async function gunzipCapped(
  bytes: Uint8Array,
  budgetBytes: number,
  name: string,
  limitBytes = MAX_DECOMPRESSED_BYTES,
): Promise<Uint8Array> {
  const overLimit = () =>
    new GunzipError(
      budgetBytes >= limitBytes
        ? `${name}: decompresses to more than the limit of ${mb(limitBytes)}; the server refuses it too.`
        : `${name}: decompresses to more than the limit of ${mb(limitBytes)} for all files together; ` +
          "upload fewer files at a time.",
    );
  if (bytes.length < 18 || bytes[0] !== 0x1f || bytes[1] !== 0x8b) {
    throw new GunzipError(`${name}: not a valid gzip file (it ends in .gz but cannot be unpacked).`);
  }
  // The size field of the last member (mod 2^32): a quick refusal before any work; it may lie, hence the count.
  if (u32le(bytes, bytes.length - 4) > budgetBytes) throw overLimit();

  const chunks: Uint8Array[] = [];
  const members: { start: number; outBytes: number; crc: number }[] = [{ start: 0, outBytes: 0, crc: 0 }];
  const count = { total: 0, over: false };
  const stream = new Gunzip((data) => {
    count.total += data.length;
    if (count.total > budgetBytes) {
      count.over = true;
      return;
    }
    const member = members[members.length - 1];
    if (member) {
      member.outBytes += data.length;
      member.crc = crc32(member.crc, data);
    }
    chunks.push(data);
  });
  stream.onmember = (offset) => members.push({ start: offset, outBytes: 0, crc: 0 });
  try {
    for (let at = 0; at < bytes.length; at += CHUNK_BYTES) {
      const end = Math.min(at + CHUNK_BYTES, bytes.length);
      stream.push(bytes.subarray(at, end), end === bytes.length);
      if (count.over) throw overLimit();
      if (end % YIELD_EVERY_BYTES < CHUNK_BYTES && end < bytes.length) await new Promise((r) => setTimeout(r, 0));
    }
  } catch (error) {
    if (error instanceof GunzipError) throw error;
    if (error instanceof RangeError) {
      throw new GunzipError(`${name}: the browser has not enough memory to unpack it; upload the files as one zip.`);
    }
    throw new GunzipError(`${name}: not a valid gzip file (it ends in .gz but cannot be unpacked).`);
  }
  // Each member's trailer (CRC-32, then length mod 2^32) ends where the next member starts.
  members.forEach((member, i) => {
    const trailerEnd = members[i + 1]?.start ?? bytes.length;
    if (u32le(bytes, trailerEnd - 8) !== member.crc || u32le(bytes, trailerEnd - 4) !== member.outBytes >>> 0) {
      throw new GunzipError(`${name}: the gzip file is damaged (its check sum or size does not match the content).`);
    }
  });
  const out = new Uint8Array(count.total);
  let offset = 0;
  for (const chunk of chunks) {
    out.set(chunk, offset);
    offset += chunk.length;
  }
  return out;
}
