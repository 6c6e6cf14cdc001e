import { describe, expect, it } from "vitest";
import { apiPath } from "@/api/paths";
import { uploadQuery } from "./upload-query";

/** The query parameters the server reads from the upload's URL (decoded as the back end decodes them). */
function sent(name: string, templateId?: string) {
  const url = apiPath("/api/v1/visits/{visit_id}/recordings", { path: { visit_id: "v 1" }, query: uploadQuery(name, templateId) }, "post");
  const parsed = new URL(url, "http://localhost");
  return { pathname: parsed.pathname, query: Object.fromEntries(parsed.searchParams) };
}

describe("uploadQuery (the upload's URL)", () => {
  it("sends the file's name, and the column template when one is chosen", () => {
    expect(sent("walk 1 & 2+.csv")).toEqual({
      pathname: "/api/v1/visits/v%201/recordings",
      query: { filename: "walk 1 & 2+.csv" },
    });
    expect(sent("lab.csv", "abc").query).toEqual({ filename: "lab.csv", column_template_id: "abc" });
  });
});
