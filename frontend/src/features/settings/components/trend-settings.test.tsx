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
      "the most sensors each visit was analysed with (recommended), default method (recommended); a visit with fewer than 10 steps",
    );
    expect(screen.queryByRole("combobox")).not.toBeInTheDocument();
  });
});
