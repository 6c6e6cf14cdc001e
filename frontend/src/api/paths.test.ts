import { describe, expect, it } from "vitest";
import { apiPath } from "./paths";

describe("apiPath", () => {
  it("fills the path parameters percent-encoded and leaves out absent query parameters", () => {
    expect(apiPath("/api/v1/analyses/{analysis_id}/steps.csv", { path: { analysis_id: "a 1/2" } })).toBe(
      "/api/v1/analyses/a%201%2F2/steps.csv",
    );
    expect(apiPath("/api/v1/audit/export.csv")).toBe("/api/v1/audit/export.csv");
    expect(
      apiPath(
        "/api/v1/visits/{visit_id}/recordings",
        { path: { visit_id: "v1" }, query: { filename: "walk 1.csv", column_template_id: null } },
        "post",
      ),
    ).toBe("/api/v1/visits/v1/recordings?filename=walk%201.csv");
  });

  it("is typed against the generated schema", () => {
    // @ts-expect-error a route the schema does not have
    apiPath("/api/v1/analysis/{analysis_id}/steps.csv", { path: { analysis_id: "a1" } });
    // @ts-expect-error a path parameter the route does not have
    apiPath("/api/v1/analyses/{analysis_id}/steps.csv", { path: { id: "a1" } });
    // @ts-expect-error the path parameter is required
    apiPath("/api/v1/analyses/{analysis_id}/steps.csv");
    // @ts-expect-error the upload's query needs the file name
    apiPath("/api/v1/visits/{visit_id}/recordings", { path: { visit_id: "v1" }, query: {} }, "post");
    // @ts-expect-error the token route has no GET: not a link
    apiPath("/api/v1/oauth/token");
    expect(apiPath("/api/v1/oauth/token", {}, "post")).toBe("/api/v1/oauth/token");
  });
});
