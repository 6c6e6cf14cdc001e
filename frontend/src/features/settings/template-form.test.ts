import { describe, expect, it } from "vitest";
import { draftProblem, draftToMapping, guessColumns, guessLocation, guessQuantityAxis, guessTimeColumn, parseSample } from "./template-form";

describe("parseSample", () => {
  it("splits the header and the first rows on the delimiter the header uses", () => {
    const text = "\uFEFFtime;LS acc x;LS acc y\r\n0.00;0.1;9.8\n0.01;0.2;9.7\n\n0.02;0.3;9.6\n";
    expect(parseSample(text, 2)).toEqual({
      delimiter: ";",
      header: ["time", "LS acc x", "LS acc y"],
      rows: [
        ["0.00", "0.1", "9.8"],
        ["0.01", "0.2", "9.7"],
      ],
    });
    expect(parseSample("t\ta\tb\n1\t2\t3").delimiter).toBe("\t");
  });
});

describe("guessing the columns from a header", () => {
  it("reads the sensor, quantity and axis from common spellings", () => {
    expect(guessLocation("left_shank_acc_x")).toBe("left_shank");
    expect(guessLocation("imu_ankle_l_ax")).toBe("left_shank");
    expect(guessLocation("Right thigh gyro z")).toBe("right_thigh");
    expect(guessLocation("sensor3_ax")).toBe("");
    expect(guessQuantityAxis("imu_ankle_l_ax")).toEqual({ quantity: "acc", axis: "x" });
    expect(guessQuantityAxis("imu_ankle_l_gz")).toEqual({ quantity: "gyr", axis: "z" });
    expect(guessQuantityAxis("Right thigh gyro z")).toEqual({ quantity: "gyr", axis: "z" });
    expect(guessQuantityAxis("left_shank_acc_y")).toEqual({ quantity: "acc", axis: "y" });
    expect(guessQuantityAxis("freeze_label")).toBeNull();
    expect(guessTimeColumn(["subject_ID", "time", "imu_ankle_l_ax"])).toBe("time");
    expect(guessTimeColumn(["stamp", "a"])).toBe("stamp");
  });

  it("maps each axis column of the pd-fog header, and nothing else", () => {
    const header = ["subject_ID", "time", "imu_ankle_l_ax", "imu_ankle_l_gy", "freeze_label"];
    expect(guessColumns(header)).toEqual([
      { column: "imu_ankle_l_ax", location: "left_shank", quantity: "acc", axis: "x", unit: "mps2" },
      { column: "imu_ankle_l_gy", location: "left_shank", quantity: "gyr", axis: "y", unit: "radps" },
    ]);
  });
});

describe("the draft", () => {
  const six = (location: string) =>
    (["acc", "gyr"] as const).flatMap((quantity) =>
      (["x", "y", "z"] as const).map((axis) => ({
        column: `${location}_${quantity}_${axis}`,
        location,
        quantity,
        axis,
        unit: quantity === "acc" ? "g" : "dps",
      })),
    );
  const draft = {
    time_column: "t ",
    time_unit: "ms" as const,
    delimiter: ";",
    columns: [...six("left_shank"), ...six("right_shank"), ...six("left_thigh")],
    optional_locations: ["left_thigh", "head"],
  };

  it("is the API's mapping, optional sensors only among the mapped ones", () => {
    expect(draftProblem(draft)).toBeNull();
    const mapping = draftToMapping(draft);
    expect(mapping).toMatchObject({ time_column: "t", time_unit: "ms", delimiter: ";", optional_locations: ["left_thigh"] });
    expect((mapping["columns"] as unknown[]).length).toBe(18);
  });

  it("names what is missing before it is sent", () => {
    expect(draftProblem({ ...draft, columns: draft.columns.slice(1) })).toBe("left_shank needs all six columns: acc_x missing.");
    expect(draftProblem({ ...draft, time_column: " " })).toBe("Give the time column.");
    const [first] = six("left_shank");
    if (!first) throw new Error("six columns");
    expect(draftProblem({ ...draft, columns: [{ ...first, location: "" }] })).toBe("Row 1: give the column and its sensor.");
    expect(draftProblem({ ...draft, columns: [] })).toBe("Map at least one sensor's six columns.");
  });
});
