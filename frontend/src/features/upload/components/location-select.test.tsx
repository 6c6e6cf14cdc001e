import { render, screen } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it, vi } from "vitest";
import type { FoundSensor } from "../proposals";
import { LocationSelect, pelvisValueFor } from "./location-select";

const lumbar: FoundSensor = {
  name: "lumbar",
  proposed_location: "lumbar",
  proposed_from: "file",
  remembered_location: null,
  device_id: null,
};
const device: FoundSensor = {
  name: "device_C81F3D2E1A07",
  proposed_location: null,
  proposed_from: null,
  remembered_location: null,
  device_id: "C8:1F:3D:2E:1A:07",
};

function picker(sensor: FoundSensor, value: string | null) {
  const onChange = vi.fn();
  render(
    <>
      <label htmlFor="loc">Location of {sensor.name}</label>
      <LocationSelect id="loc" sensor={sensor} value={value} onChange={onChange} />
    </>,
  );
  return { select: screen.getByLabelText(`Location of ${sensor.name}`), onChange };
}

describe("LocationSelect", () => {
  it("offers the pelvis as one choice, shown as chosen (and proposed) for a lumbar sensor", () => {
    const { select } = picker(lumbar, "lumbar");
    const pelvis = screen.getByRole("option", { name: "Pelvis (lumbar / sacrum) (proposed)" });
    expect(select).toHaveValue("pelvis");
    expect((pelvis as HTMLOptionElement).selected).toBe(true);
    expect(screen.getAllByRole("option").map((o) => o.textContent)).toEqual([
      "not a leg or pelvis sensor (ignore)",
      "Left shank",
      "Right shank",
      "Left thigh",
      "Right thigh",
      "Pelvis (lumbar / sacrum) (proposed)",
    ]);
  });

  it("keeps the sensor's own pelvis name when the pelvis is chosen again, and null for ignore", async () => {
    const user = userEvent.setup();
    const { select, onChange } = picker(lumbar, null);
    await user.selectOptions(select, "pelvis");
    expect(onChange).toHaveBeenLastCalledWith("lumbar");
    await user.selectOptions(select, "left_shank");
    expect(onChange).toHaveBeenLastCalledWith("left_shank");
  });

  it("maps a device without a pelvis name to 'pelvis'", async () => {
    const user = userEvent.setup();
    const { select, onChange } = picker(device, "left_shank");
    expect(screen.getByRole("option", { name: "Pelvis (lumbar / sacrum)" })).toBeInTheDocument();
    await user.selectOptions(select, "pelvis");
    expect(onChange).toHaveBeenLastCalledWith("pelvis");
    await user.selectOptions(select, "");
    expect(onChange).toHaveBeenLastCalledWith(null);
  });

  it("takes the pelvis name from the proposal, the registry or the sensor's name", () => {
    expect(pelvisValueFor({ ...device, remembered_location: "sacrum" })).toBe("sacrum");
    expect(pelvisValueFor({ ...device, name: "sacrum" })).toBe("sacrum");
    expect(pelvisValueFor(device)).toBe("pelvis");
  });
});
