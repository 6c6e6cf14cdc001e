/**
 * Estimation methods by their API ids ("best", "paper", …) and the names a clinician reads: the one place that
 * maps them, used by the wizard, the session page, the comparison panel and the settings.
 */

export interface MethodLabel {
  /** In a running text or a heading after "4 sensors ·": "improved estimator". */
  short: string;
  /** In a choice (radio button, option): "GaitLab's improved estimator (default)". */
  long: string;
  /** A baseline the estimator is measured against in research, not a method for patients' results. */
  research: boolean;
}

export const METHOD_LABELS: Readonly<Record<string, MethodLabel>> = {
  best: { short: "improved estimator", long: "GaitLab's improved estimator (default)", research: false },
  paper: {
    short: "paper's method",
    long: "The paper's method (Nouriani et al., the published reference)",
    research: false,
  },
  complementary: {
    short: "complementary filter (research comparison)",
    long: "Complementary filter — research comparison only, less accurate",
    research: true,
  },
  gyro: {
    short: "gyroscope integration (research comparison)",
    long: "Gyroscope integration — research comparison only, less accurate",
    research: true,
  },
};

/** The methods a clinic chooses from (the wizard, the comparison panel, the trends setting), default first. */
export const CLINICAL_METHODS = ["best", "paper"] as const;

/** A method's clinician name; an id this front end does not know is shown as it is. */
export function methodLabel(method: string, form: "short" | "long" = "short"): string {
  return METHOD_LABELS[method]?.[form] ?? method;
}

export function isResearchMethod(method: string): boolean {
  return METHOD_LABELS[method]?.research ?? false;
}
