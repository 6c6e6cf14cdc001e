import { queryOptions, useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { ME_QUERY_KEY } from "@/lib/query-client";

export type Me = Schemas["MeOut"];
export type LoginIn = Schemas["LoginIn"];

export const meQueryOptions = queryOptions({
  queryKey: ME_QUERY_KEY,
  queryFn: ({ signal }) => unwrap(api.GET("/api/v1/auth/me", { signal })),
  retry: false,
  staleTime: 5 * 60_000,
});

/** The signed-in user; an ApiError with status 401 when nobody is signed in. */
export function useMe() {
  return useQuery(meQueryOptions);
}

/** Reads the signed-in user from the cache only (never asks the server; for the header). */
export function useCachedMe() {
  return useQuery({ ...meQueryOptions, enabled: false });
}

export function useSignIn() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: LoginIn) => unwrap(api.POST("/api/v1/auth/login", { body })),
    onSuccess: (me) => {
      queryClient.setQueryData(ME_QUERY_KEY, me);
    },
  });
}

export function useSignOut() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: async () => {
      const { response } = await api.POST("/api/v1/auth/logout");
      return response.ok;
    },
    onSettled: () => {
      queryClient.clear();
    },
  });
}
