import { describe, expect, it } from "vitest";
import { fileSize } from "./format";

describe("fileSize", () => {
  it("says a small file's size in bytes or kB, not as 0.00 MB", () => {
    expect(fileSize(22)).toBe("22 bytes");
    expect(fileSize(14_400)).toBe("14 kB");
    expect(fileSize(5_450_000)).toBe("5.45 MB");
  });
});
