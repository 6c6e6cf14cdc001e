import { screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { describe, expect, it } from "vitest";
import { jsonResponse, mockFetch, renderWithProviders } from "@/testing/test-utils";
import { trendAnalysis } from "@/testing/trends";
import { ReanalyseOffer } from "./reanalyse-notice";
import { TrendCharts } from "./trend-charts";

const PATIENT = "3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21";
const NOTICE = /were analysed with an earlier version of the step-length estimation/;

/** A trends answer whose analyses (one per visit) are on an older version where `older` says so. */
function trends(older: boolean[]) {
  return {
    patient_id: PATIENT,
    shown: { trend_sensors: null, trend_method: "best", min_steps_for_mean: 10, label: "" },
    visits: [],
    analyses: older.map((o, i) =>
      trendAnalysis(i, {
        config_label: "",
        n_steps_found: 80,
        n_steps_used: 60,
        length_version: o ? "gaitcore-0.3.1" : "gaitcore-0.3.2",
        older_version: o,
      }),
    ),
    current_length_version: "gaitcore-0.3.2",
    visits_on_older_version: older.filter(Boolean).length,
    metrics: [],
  };
}

/** The API: the signed-in user (`role`), the trends and the re-analysis; `requests` lists the user and
 * re-analysis calls in the order asked. */
function serve(body: ReturnType<typeof trends>, role = "clinician", statuses: Record<string, string> = {}) {
  const requests: string[] = [];
  mockFetch((request) => {
    const path = new URL(request.url).pathname;
    const polled = /^\/api\/v1\/analyses\/(n\d)$/.exec(path)?.[1];
    if (polled && statuses[polled]) return Promise.resolve(jsonResponse({ id: polled, status: statuses[polled], progress: 0 }));
    if (path === "/api/v1/auth/me") {
      requests.push(path);
      return Promise.resolve(jsonResponse({ id: "u1", email: "c@x.test", display_name: "Dr Example", role }));
    }
    if (path === `/api/v1/patients/${PATIENT}/trends`) return Promise.resolve(jsonResponse(body));
    if (request.method === "POST" && path === `/api/v1/patients/${PATIENT}/reanalyze`) {
      requests.push(path);
      return Promise.resolve(jsonResponse({ items: [{ id: "n1" }, { id: "n2" }, { id: "n3" }] }, 202));
    }
    return Promise.resolve(jsonResponse({ detail: "not found" }, 404));
  });
  return requests;
}

describe("the notice after a software upgrade", () => {
  it("says how many visits are on an earlier step-length version and queues their re-analysis", async () => {
    const requests = serve(trends([true, true, false]));
    renderWithProviders(<TrendCharts patientId={PATIENT} />);
    expect(
      await screen.findByText(
        /2 visits were analysed with an earlier version of the step-length estimation; their changes cannot be compared with newer visits until they are re-analysed\./,
      ),
    ).toBeInTheDocument();
    expect(await screen.findByText(/with the current version \(gaitcore-0\.3\.2\)/)).toBeInTheDocument();
    await userEvent.click(await screen.findByRole("button", { name: "Re-analyse the visits" }));
    expect(
      await screen.findByText(/3 analyses queued with the current version: 0 of 3 finished so far; the trends update as they finish\./),
    ).toBeInTheDocument();
    expect(requests).toEqual(["/api/v1/auth/me", `/api/v1/patients/${PATIENT}/reanalyze`]);
  });

  it("is not shown when every visit is on the running version", async () => {
    serve(trends([false, false]));
    renderWithProviders(<TrendCharts patientId={PATIENT} />);
    expect(await screen.findByText(/No finished analyses yet/)).toBeInTheDocument();
    expect(screen.queryByText(NOTICE)).not.toBeInTheDocument();
    expect(screen.queryByRole("button", { name: "Re-analyse the visits" })).not.toBeInTheDocument();
  });

  it("says it to a viewer without a button they could not use", async () => {
    const requests = serve(trends([true]), "viewer");
    renderWithProviders(<TrendCharts patientId={PATIENT} />);
    expect(await screen.findByText(/1 visit was analysed with an earlier version/)).toBeInTheDocument();
    await waitFor(() => {
      expect(requests).toEqual(["/api/v1/auth/me"]);
    });
    await new Promise((resolve) => setTimeout(resolve, 50)); // the user's role reaches the notice
    expect(screen.getByText(/1 visit was analysed/)).toHaveTextContent(
      "1 visit was analysed with an earlier version of the step-length estimation; its changes cannot be compared with newer visits until it is re-analysed.",
    );
    expect(screen.queryByText(/Analyse the recordings again/)).not.toBeInTheDocument();
    expect(screen.queryByRole("button", { name: "Re-analyse the visits" })).not.toBeInTheDocument();
  });

  it("can be put off for now", async () => {
    serve(trends([true, true]));
    renderWithProviders(<TrendCharts patientId={PATIENT} />);
    await userEvent.click(await screen.findByRole("button", { name: "Not now" }));
    expect(screen.queryByText(NOTICE)).not.toBeInTheDocument();
  });
});

describe("the offer after a change of body size (the same notice)", () => {
  it("says why and queues with the new body size", async () => {
    const requests = serve(trends([]));
    renderWithProviders(<ReanalyseOffer patientId={PATIENT} onDone={() => undefined} />);
    expect(
      await screen.findByText(
        "The height or a segment length changed: the step lengths of this patient's earlier visits were computed with the old values. Analyse their recordings again with the new ones? (The earlier results are kept.)",
      ),
    ).toBeInTheDocument();
    await userEvent.click(screen.getByRole("button", { name: "Re-analyse the visits" }));
    expect(
      await screen.findByText(/3 analyses queued with the new body size: 0 of 3 finished so far; the trends update as they finish\./),
    ).toBeInTheDocument();
    expect(requests).toEqual(["/api/v1/auth/me", `/api/v1/patients/${PATIENT}/reanalyze`]);
  });
});

describe("the queued re-analyses move while they run (newuser2 item 29)", () => {
  it("says how many have finished, with a progress bar, until all have", async () => {
    const statuses: Record<string, string> = { n1: "done", n2: "running", n3: "queued" };
    serve(trends([]), "clinician", statuses);
    renderWithProviders(<ReanalyseOffer patientId={PATIENT} onDone={() => undefined} />);
    await userEvent.click(await screen.findByRole("button", { name: "Re-analyse the visits" }));
    expect(await screen.findByText(/3 analyses queued with the new body size: 1 of 3 finished so far/)).toBeInTheDocument();
    expect(screen.getByRole("progressbar", { name: "Re-analyses finished" })).toHaveAttribute("value", "1");
    statuses["n2"] = "done";
    statuses["n3"] = "failed";
    expect(
      await screen.findByText(/3 analyses with the new body size finished \(1 failed: see the visits\); the trends show them\./, undefined, {
        timeout: 4000,
      }),
    ).toBeInTheDocument();
    expect(screen.queryByRole("progressbar")).not.toBeInTheDocument();
  });
});
