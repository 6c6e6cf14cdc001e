import type { paths } from "@/api/schema";

/** The upload's query parameters, as the generated schema types them. */
export type UploadQuery = paths["/api/v1/visits/{visit_id}/recordings"]["post"]["parameters"]["query"];

/** The upload's query: the file's name, and the saved column template when one is chosen. */
export function uploadQuery(name: string, templateId?: string): UploadQuery {
  return templateId ? { filename: name, column_template_id: templateId } : { filename: name };
}
