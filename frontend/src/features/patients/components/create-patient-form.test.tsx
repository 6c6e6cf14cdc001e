import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { CreatePatientForm } from "./create-patient-form";

describe("CreatePatientForm", () => {
  it("sends what was typed, a measured shank to the millimetre included, and leaves empty lengths out", async () => {
    const posted: unknown[] = [];
    mockFetch(async (request) => {
      posted.push(await request.json());
      return jsonResponse({ id: "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21" }, 201);
    });
    renderWithProviders(<CreatePatientForm />);
    await userEvent.type(screen.getByLabelText("Medical record number"), " MRN-7 ");
    await userEvent.type(screen.getByLabelText("Full name"), "Ada Example");
    await userEvent.selectOptions(screen.getByLabelText("Sex"), "female");
    await userEvent.type(screen.getByLabelText("Height (m)"), "1.68");
    const shank = screen.getByLabelText("Left shank length, knee to ankle (m)");
    await userEvent.type(shank, "0.425");
    // the browser would refuse to submit a value off the field's step: millimetres must be valid
    expect((shank as HTMLInputElement).validity.valid).toBe(true);
    await userEvent.click(screen.getByRole("button", { name: "Create patient" }));
    await waitFor(() => {
      expect(posted).toHaveLength(1);
    });
    expect(posted[0]).toEqual({ mrn: "MRN-7", name: "Ada Example", sex: "female", height_m: 1.68, shank_left_m: 0.425 });
  });

  it("says a height typed in centimetres must be in metres and offers the metres", async () => {
    const posted: unknown[] = [];
    mockFetch(async (request) => {
      posted.push(await request.json());
      return jsonResponse({ id: "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21" }, 201);
    });
    renderWithProviders(<CreatePatientForm />);
    const height = screen.getByLabelText<HTMLInputElement>("Height (m)");
    expect(height).toHaveAccessibleDescription("In metres, e.g. 1.72.");
    await userEvent.type(height, "172");
    expect(height.validationMessage).toBe("Type the length in metres, e.g. 1.72 (did you mean 1.72 m?).");
    expect(height).toHaveAccessibleDescription(/did you mean 1.72 m\?/);
    await userEvent.click(screen.getByRole("button", { name: "Use 1.72 m" }));
    expect(height.value).toBe("1.72");
    expect(height.validationMessage).toBe("");
    const shank = screen.getByLabelText<HTMLInputElement>("Left shank length, knee to ankle (m)");
    await userEvent.type(shank, "42.5");
    expect(screen.getByRole("button", { name: "Use 0.425 m" })).toBeInTheDocument();
    await userEvent.clear(shank);
    await userEvent.type(shank, "2");
    expect(shank.validationMessage).toBe("Type the length in metres, e.g. 0.42.");
    expect(screen.queryByRole("button", { name: /^Use / })).not.toBeInTheDocument();
  });
});
