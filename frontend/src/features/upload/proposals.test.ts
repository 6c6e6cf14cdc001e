import { describe, expect, it } from "vitest";
import { initialMapping, proposalNote, type FoundSensor } from "./proposals";

const remembered: FoundSensor = {
  name: "device_EB942CED9472",
  proposed_location: "left_shank",
  proposed_from: "remembered",
  remembered_location: "left_shank",
  device_id: "EB:94:2C:ED:94:72",
};
const unknown: FoundSensor = {
  name: "device_C81F3D2E1A07",
  proposed_location: null,
  proposed_from: null,
  remembered_location: null,
  device_id: "C8:1F:3D:2E:1A:07",
};

describe("upload proposals", () => {
  it("starts from the remembered and proposed locations", () => {
    expect(initialMapping([remembered, unknown])).toEqual({
      device_EB942CED9472: "left_shank",
      device_C81F3D2E1A07: null,
    });
  });
  it("says where a proposal comes from", () => {
    expect(proposalNote(remembered)).toBe("remembered for this device");
    expect(proposalNote(unknown)).toBe("new device: choose its location (it will be remembered)");
    expect(proposalNote({ ...remembered, proposed_location: null, remembered_location: "chest" })).toBe(
      "remembered as chest (not a leg or pelvis location)",
    );
    expect(proposalNote({ name: "left_shank", proposed_location: "left_shank", device_id: null })).toBe(
      "named in the file",
    );
    expect(proposalNote({ name: "pelvis", proposed_location: null, device_id: null })).toBeNull();
    // HuGaDB names no sensor: its locations come from the column positions (newuser2 item 16)
    const hugadb = { name: "left_shank", proposed_location: "left_shank", proposed_from: "file" as const, device_id: null };
    expect(proposalNote(hugadb, "hugadb")).toBe("from the column positions of the HuGaDB format");
    expect(proposalNote(hugadb, "wide_csv")).toBe("from the column mapping");
    expect(proposalNote(hugadb, "canonical")).toBe("named in the file");
  });
});
