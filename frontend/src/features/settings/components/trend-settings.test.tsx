import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { TrendSettingsCard } from "./trend-settings";

const saved = { trend_sensors: null, trend_method: "best", min_steps_for_mean: 10 };

describe("TrendSettingsCard", () => {
  it("lets an admin choose the configuration, method and minimum of steps trends and reports use", async () => {
    const puts: string[] = [];
    mockFetch(async (request) => {
      if (request.method === "PUT") {
        const body = await request.clone().text();
        puts.push(body);
        return jsonResponse(JSON.parse(body) as object);
      }
      return jsonResponse(saved);
    });
    renderWithProviders(<TrendSettingsCard canEdit />);
    const user = userEvent.setup();
    await user.selectOptions(await screen.findByLabelText("Sensor configuration"), "2");
    await user.selectOptions(screen.getByLabelText("Method"), "paper");
    const min = screen.getByLabelText("Minimum of steps behind a reliable mean");
    await user.clear(min);
    await user.type(min, "25");
    await user.click(screen.getByRole("button", { name: "Save what trends and reports show" }));
    await waitFor(() => {
      expect(puts).toHaveLength(1);
    });
    expect(JSON.parse(puts[0] ?? "{}")).toEqual({ trend_sensors: 2, trend_method: "paper", min_steps_for_mean: 25 });
    expect(await screen.findByRole("status")).toHaveTextContent("Saved");
  });

  it("shows everyone else the choice in words, without controls", async () => {
    mockFetch(() => Promise.resolve(jsonResponse(saved)));
    renderWithProviders(<TrendSettingsCard canEdit={false} />);
    expect(await screen.findByTestId("trend-settings")).toHaveTextContent(
      "the most sensors each visit was analysed with (recommended), with the improved estimator; a visit with fewer than 10 steps",
    );
    expect(screen.queryByRole("combobox")).not.toBeInTheDocument();
  });

  it("offers the clinic's methods by name, not the research baselines", async () => {
    mockFetch(() => Promise.resolve(jsonResponse(saved)));
    renderWithProviders(<TrendSettingsCard canEdit />);
    const method = await screen.findByLabelText("Method");
    const options = [...method.querySelectorAll("option")].map((o) => o.textContent);
    expect(options).toEqual([
      "GaitLab's improved estimator (default)",
      "The paper's method (Nouriani et al., the published reference)",
    ]);
    expect(screen.queryByText(/Complementary filter|Gyroscope integration/)).not.toBeInTheDocument();
  });

  it("keeps a baseline saved earlier, labelled as a research comparison", async () => {
    mockFetch(() => Promise.resolve(jsonResponse({ ...saved, trend_method: "complementary" })));
    renderWithProviders(<TrendSettingsCard canEdit />);
    const method = await screen.findByLabelText<HTMLSelectElement>("Method");
    expect(method.value).toBe("complementary");
    expect(method.selectedOptions[0]).toHaveTextContent("Complementary filter — research comparison only");
    expect(screen.getByRole("note")).toHaveTextContent(/should use GaitLab's improved estimator/);
  });
});
