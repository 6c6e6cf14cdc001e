import { describe, expect, it } from "vitest";
import { serverFilename } from "./ehr";

describe("serverFilename", () => {
  it("reads the RFC 8187 name, else the plain one, else nothing", () => {
    const both = `attachment; filename="fhir_MRN-1_2026-03-01.fhir.json"; filename*=UTF-8''fhir_MRN-1_2026-03-01.fhir.json`;
    expect(serverFilename(both)).toBe("fhir_MRN-1_2026-03-01.fhir.json");
    expect(serverFilename(`attachment; filename="a_.csv"; filename*=UTF-8''a%C3%A9.csv`)).toBe("aé.csv");
    expect(serverFilename(`attachment; filename="plain.json"`)).toBe("plain.json");
    expect(serverFilename(`attachment; filename="x.json"; filename*=UTF-8''%E0%A4%A`)).toBe("x.json");
    expect(serverFilename(null)).toBeUndefined();
  });
});
