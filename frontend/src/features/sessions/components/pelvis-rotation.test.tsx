import { render, screen } from "@testing-library/react";
import { describe, expect, it } from "vitest";
import { PelvisRotationNote, pelvisRotationText } from "./pelvis-rotation";

describe("pelvis rotation note", () => {
  it("names the pelvis sensor and the size of the rotation", () => {
    render(<PelvisRotationNote metrics={{ pelvis_rotation: { source: "lumbar", amplitude_deg: 4.26 } }} sensors={4} />);
    expect(
      screen.getByText(
        "Pelvis rotation: measured by the lumbar sensor (lower back) (±4.3° over a stride); the step lengths include how far the leading hip is ahead at each heel strike.",
      ),
    ).toBeInTheDocument();
  });
  it("says when it came from the thighs, was not measured, or is not used", () => {
    expect(pelvisRotationText({ pelvis_rotation: { source: "thighs", amplitude_deg: null } }, 4)).toMatch(
      /^Pelvis rotation: estimated from the thigh sensors; /,
    );
    expect(pelvisRotationText({ pelvis_rotation: { source: null, amplitude_deg: null } }, 3)).toBe(
      "Pelvis rotation: not measured (no pelvis sensor on the legs' clock); the step lengths take both hips side by side.",
    );
    expect(pelvisRotationText({ pelvis_rotation: { source: null, amplitude_deg: null } }, 2)).toMatch(/not used/);
    expect(pelvisRotationText({ pelvis_rotation: { source: "sacrum", amplitude_deg: 3 } }, 3)).toMatch(
      /measured by the sacrum sensor \(±3\.0° over a stride\)/,
    );
  });
  it("says nothing for an analysis made before the field existed", () => {
    expect(pelvisRotationText({}, 4)).toBeNull();
    const { container } = render(<PelvisRotationNote metrics={{}} sensors={4} />);
    expect(container).toBeEmptyDOMElement();
  });
});
