import { describe, expect, it } from "vitest";
import { configName } from "./configurations";
import { CLINICAL_METHODS, isResearchMethod, methodLabel } from "./methods";

describe("method labels", () => {
  it("names an analysis' configuration with the method's clinician name, never its API id", () => {
    expect(configName(4, null, "best")).toBe("4 sensors · improved estimator");
    expect(configName(3, "left", "paper")).toBe("3 sensors (left thigh) · paper's method");
    expect(configName(2, null, "gyro")).toBe("2 sensors · gyroscope integration (research comparison)");
    expect(configName(2, null, "future")).toBe("2 sensors · future"); // unknown id: shown as it is
  });

  it("offers clinics the improved estimator first and marks only the baselines as research", () => {
    expect(CLINICAL_METHODS).toEqual(["best", "paper"]);
    expect(methodLabel("best", "long")).toBe("GaitLab's improved estimator (default)");
    expect(CLINICAL_METHODS.some(isResearchMethod)).toBe(false);
    expect(isResearchMethod("complementary") && isResearchMethod("gyro")).toBe(true);
  });
});
