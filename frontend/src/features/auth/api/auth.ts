import { queryOptions, useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { api, noContent, unwrap, type Schemas } from "@/api/client";
import { ME_QUERY_KEY } from "@/lib/query-client";

export type Me = Schemas["MeOut"];
export type LoginIn = Schemas["LoginIn"];
export type TotpEnrolIn = Schemas["TotpEnrolIn"];
export type TotpEnrolment = Schemas["TotpEnrolmentOut"];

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

/** Start (or restart) setting up an authenticator: a new pending secret, for the password (and the current
 * code when the account has an authenticator). The one in use keeps working until the new one is confirmed. */
export function useStartTotpEnrolment() {
  return useMutation({
    mutationFn: (body: TotpEnrolIn) => unwrap(api.POST("/api/v1/auth/totp", { body })),
  });
}

/** Make the pending secret the account's authenticator, with a current code of it (204). */
export function useConfirmTotp() {
  return useMutation({
    mutationFn: (code: string) => noContent(api.POST("/api/v1/auth/totp/confirm", { body: { code } })),
  });
}
