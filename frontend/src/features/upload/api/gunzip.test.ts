import { gzipSync, strFromU8, strToU8 } from "fflate";
import { describe, expect, it } from "vitest";
import { gunzipCapped, GunzipError } from "./gunzip";

function concat(...parts: Uint8Array[]): Uint8Array {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** A copy with the trailer's 4-byte field at `fromEnd` bytes before the end set to `value` (little-endian). */
function withTrailerField(gz: Uint8Array, fromEnd: number, value: number): Uint8Array {
  const copy = gz.slice();
  new DataView(copy.buffer).setUint32(copy.length - fromEnd, value >>> 0, true);
  return copy;
}

const text = (n: number) => "0.0078,0.16,-0.3\n".repeat(Math.ceil(n / 17)).slice(0, n);

describe("gunzipCapped", () => {
  it("unpacks a gzip file exactly", async () => {
    const content = text(100_000);
    expect(strFromU8(await gunzipCapped(gzipSync(strToU8(content)), 1e9, "LS.csv.gz"))).toBe(content);
  });

  it("unpacks every member of a concatenated gzip file, as the server's gzip does", async () => {
    const gz = concat(gzipSync(strToU8("first,")), gzipSync(strToU8(text(50_000))), gzipSync(strToU8(",last")));
    expect(strFromU8(await gunzipCapped(gz, 1e9, "LS.csv.gz"))).toBe("first," + text(50_000) + ",last");
  });

  it("refuses a bomb whose size field is honest before decompressing", async () => {
    const bomb = gzipSync(new Uint8Array(5_000_000)); // about 5 KB
    await expect(gunzipCapped(bomb, 1_000_000, "LS.csv.gz", 1_000_000)).rejects.toThrow(
      "LS.csv.gz: decompresses to more than the limit of 1 MB; the server refuses it too.",
    );
  });

  it("refuses a bomb whose size field lies small, by counting the bytes", async () => {
    const bomb = withTrailerField(gzipSync(new Uint8Array(5_000_000)), 4, 10);
    await expect(gunzipCapped(bomb, 1_000_000, "LS.csv.gz")).rejects.toThrow("decompresses to more than the limit");
  });

  it("refuses a many-member bomb whose last member is small", async () => {
    const member = gzipSync(new Uint8Array(400_000));
    const bomb = concat(...Array.from({ length: 5 }, () => member), gzipSync(strToU8("x")));
    await expect(gunzipCapped(bomb, 1_000_000, "LS.csv.gz")).rejects.toThrow("decompresses to more than the limit");
  });

  it("refuses a size field that does not match the content instead of truncating to it", async () => {
    const gz = withTrailerField(gzipSync(strToU8(text(100_000))), 4, 10);
    await expect(gunzipCapped(gz, 1e9, "LS.csv.gz")).rejects.toThrow("LS.csv.gz: the gzip file is damaged");
  });

  it("refuses a damaged check sum", async () => {
    const gz = gzipSync(strToU8(text(1000)));
    const broken = withTrailerField(gz, 8, new DataView(gz.buffer).getUint32(gz.length - 8, true) ^ 1);
    await expect(gunzipCapped(broken, 1e9, "LS.csv.gz")).rejects.toThrow("the gzip file is damaged");
  });

  it("refuses a truncated file and one that is not gzip", async () => {
    const gz = gzipSync(strToU8(text(100_000)));
    await expect(gunzipCapped(gz.subarray(0, gz.length - 20), 1e9, "a.gz")).rejects.toBeInstanceOf(GunzipError);
    await expect(gunzipCapped(strToU8("not gzip at all, really"), 1e9, "b.gz")).rejects.toThrow(
      "b.gz: not a valid gzip file",
    );
  });
});
