import { gzipSync, strToU8, strFromU8, unzipSync } from "fflate";
import { describe, expect, it } from "vitest";
// eslint-disable-next-line no-restricted-imports -- the server's settings, read as text to compare their default
import serverConfig from "../../../../../backend/gaitlab/config.py?raw";
import { MAX_DECOMPRESSED_BYTES } from "./gunzip";
import { prepareUpload, zipName, type PickedFile } from "./upload";

const HEADER = "Gait Up - Physilog data export\nTime,Gyro X\n0.0078,0.16\n";

function picked(path: string, bytes: Uint8Array): PickedFile {
  return { path, file: new File([new Uint8Array(bytes)], path.split("/").pop() ?? path) };
}

async function zipEntries(body: Blob): Promise<Record<string, string>> {
  const entries = unzipSync(new Uint8Array(await body.arrayBuffer()));
  return Object.fromEntries(Object.entries(entries).map(([name, bytes]) => [name, strFromU8(bytes)]));
}

describe("prepareUpload", () => {
  it("sends a single file as it is, a .gz included (the server unpacks a lone gzip)", async () => {
    const gz = picked("pt5.csv.gz", gzipSync(strToU8("subject_ID,time\n")));
    const { name, body } = await prepareUpload([gz]);
    expect(name).toBe("pt5.csv.gz");
    expect(body).toBe(gz.file);
  });

  it("unpacks gzip-compressed files before zipping several (the server refuses archives inside a zip)", async () => {
    const files = [
      picked("LS.csv.gz", gzipSync(strToU8(HEADER + "left"))),
      picked("RS.CSV.GZ", gzipSync(strToU8(HEADER + "right"))),
      picked("SA.csv", strToU8(HEADER + "sacrum")),
    ];
    const { name, body } = await prepareUpload(files);
    expect(name).toBe("LS+RS+SA.zip");
    expect(await zipEntries(body)).toEqual({
      "LS.csv": HEADER + "left",
      "RS.CSV": HEADER + "right",
      "SA.csv": HEADER + "sacrum",
    });
  });

  it("keeps a folder's paths, unpacked", async () => {
    const files = [
      picked("Sub_FZ/IMU/LS.csv.gz", gzipSync(strToU8("a"))),
      picked("Sub_FZ/IMU/RS.csv.gz", gzipSync(strToU8("b"))),
    ];
    const { name, body } = await prepareUpload(files);
    expect(name).toBe("Sub_FZ.zip");
    expect(Object.keys(await zipEntries(body)).sort()).toEqual(["Sub_FZ/IMU/LS.csv", "Sub_FZ/IMU/RS.csv"]);
  });

  it("says which file is broken when a .gz cannot be unpacked", async () => {
    const files = [picked("LS.csv.gz", strToU8("not gzip at all")), picked("RS.csv", strToU8("b"))];
    await expect(prepareUpload(files)).rejects.toThrow("LS.csv.gz: not a valid gzip file");
  });

  it("refuses a zip picked together with other files, saying what to do", async () => {
    const files = [picked("walk.zip", strToU8("PK")), picked("RS.csv", strToU8("b"))];
    await expect(prepareUpload(files)).rejects.toThrow("walk.zip: a zip cannot be uploaded together with other files");
  });

  it("refuses a bomb spread over several files against the server's limit for all files together", async () => {
    // Each file unpacks to 60 % of the limit: each one passes alone, two together do not.
    const limit = 2_000_000;
    const part = gzipSync(new Uint8Array(limit * 0.6));
    const files = [picked("LS.csv.gz", part), picked("RS.csv.gz", part), picked("SA.csv", strToU8("c"))];
    await expect(prepareUpload(files.slice(1), limit)).resolves.toBeDefined();
    await expect(prepareUpload(files, limit)).rejects.toThrow("RS.csv.gz: decompresses to more than the limit of 1.9 MB");
  });

  it("uses the server's default decompression limit (backend/gaitlab/config.py)", () => {
    const declared = /max_decompressed_bytes: int = Field\(\s*default=([\d\s*_]+),/.exec(serverConfig)?.[1];
    expect(declared).toBeDefined();
    const factors = (declared ?? "").split("*").map((factor) => Number(factor.trim().replaceAll("_", "")));
    const serverDefault = factors.reduce((product, factor) => product * factor, 1);
    expect(MAX_DECOMPRESSED_BYTES).toBe(serverDefault);
  });

  it("refuses two picked files that would share one name in the zip, naming both", async () => {
    const files = [picked("LS.csv", strToU8("a")), picked("LS.csv.gz", gzipSync(strToU8("b")))];
    await expect(prepareUpload(files)).rejects.toThrow("LS.csv and LS.csv.gz would both be sent as LS.csv");
  });
});

describe("zipName (the recording's name on the visit and session pages)", () => {
  it("names loose files after what they share, or after themselves, never a generic 'recording.zip'", () => {
    const tripod = ["LF.csv.gz", "LH.csv.gz", "LS.csv.gz", "RF.csv.gz", "RL.csv.gz", "RS.csv.gz", "SA.csv.gz"];
    expect(zipName(tripod)).toBe("LF+LH+LS+RF+RL+RS+SA.zip");
    const metabase = [
      "1_MetaWear_2021-10-29T10.18.39.911_EB942CED9472_Accelerometer_100.000Hz_1.5.1.csv",
      "1_MetaWear_2021-10-29T10.18.39.911_EB942CED9472_Gyroscope_100.000Hz_1.5.1.csv",
    ];
    expect(zipName(metabase)).toBe("1_MetaWear_2021-10-29T10.18.39.911_EB942CED9472.zip");
    const many = Array.from({ length: 12 }, (_, i) => `sensor ${String(i)} (left).csv`);
    expect(zipName(many)).toBe("sensor.zip");
    expect(zipName(["a.csv", "b.csv", ...Array.from({ length: 30 }, (_, i) => `x${String(i)}.csv`)])).toBe("a+31-more.zip");
    expect(zipName(["Sub_FZ/IMU/LS.csv.gz", "Sub_FZ/IMU/RS.csv.gz"])).toBe("Sub_FZ.zip");
  });
});
