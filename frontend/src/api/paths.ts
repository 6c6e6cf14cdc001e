import { createQuerySerializer, defaultPathSerializer } from "openapi-fetch";
import type { paths } from "./schema";

type Method = "get" | "put" | "post" | "delete" | "patch";

/** The methods the generated schema declares for `P` (`get?: never` and the like are left out). */
type MethodsOf<P extends keyof paths> = {
  [M in Method]: paths[P][M] extends undefined ? never : M;
}[Method];

/** The path and query parameters of the operation `M` on `P`, as the generated schema types them. */
type UrlParams<P extends keyof paths, M extends Method> =
  NonNullable<paths[P][M]> extends { parameters: infer R } ? Pick<R, ("path" | "query") & keyof R> : never;

/** The parameters argument, required when the route has a required path or query parameter; no valid
 * arguments when the route lacks the method (a link to a route without GET). */
type Args<P extends keyof paths, M extends Method> = [M] extends [never]
  ? [params: never, method: never]
  : Record<string, never> extends UrlParams<P, M>
    ? [params?: UrlParams<P, M>, method?: M]
    : [params: UrlParams<P, M>, method?: M];

const serializeQuery = createQuerySerializer();

/**
 * The relative URL of an API route, for what openapi-fetch cannot send: links the browser follows (downloads
 * with the session cookie) and the upload's XMLHttpRequest (for its progress events). Typed against the
 * generated `paths`, so a renamed route, path parameter or query parameter fails `tsc`; serialised like
 * openapi-fetch's own requests (path parameters percent-encoded, query in form style, null and undefined left out).
 *
 * @param path the route as the schema names it, e.g. `"/api/v1/analyses/{analysis_id}/steps.csv"`
 * @param params its `path` and `query` parameters (omit for a route with none)
 * @param method the operation whose parameters apply (default "get": a link)
 */
export function apiPath<P extends keyof paths, M extends MethodsOf<P> = "get" & MethodsOf<P>>(
  path: P,
  ...[params]: Args<P, M>
): string {
  // the method argument only selects the parameters' type
  const given = (params ?? {}) as { path?: Record<string, unknown>; query?: Record<string, unknown> };
  const pathname = given.path ? defaultPathSerializer(path, given.path) : path;
  const search = given.query ? serializeQuery(given.query) : "";
  return search ? `${pathname}?${search}` : pathname;
}
