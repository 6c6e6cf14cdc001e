import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { queryKeys } from "@/api/query-keys";

export type TrendSettings = Schemas["TrendSettings"];

const KEY = queryKeys.settings.trends;

/** What the clinic's trends, reports and FHIR exports show (any member reads it). */
export function useTrendSettings() {
  return useQuery({ queryKey: KEY, queryFn: ({ signal }) => unwrap(api.GET("/api/v1/settings/trends", { signal })) });
}

/** Change it (admins only); the trends and reports of every patient follow. */
export function usePutTrendSettings() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: TrendSettings) => unwrap(api.PUT("/api/v1/settings/trends", { body })),
    onSuccess: async (saved) => {
      queryClient.setQueryData(KEY, saved);
      await queryClient.invalidateQueries({ queryKey: queryKeys.patients.all });
    },
  });
}
