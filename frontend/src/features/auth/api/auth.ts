import { queryOptions, useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useCallback } from "react";
import { api, csrfToken, noContent, unwrap, type Schemas } from "@/api/client";
import { ApiError } from "@/api/errors";
import { mutationKeys } from "@/api/query-keys";
import { ME_QUERY_KEY } from "@/lib/query-client";

export type Me = Schemas["MeOut"];
export type LoginIn = Schemas["LoginIn"];
export type TotpEnrolIn = Schemas["TotpEnrolIn"];
export type TotpEnrolment = Schemas["TotpEnrolmentOut"];

/**
 * Without the `gaitlab_csrf` cookie (set with the session at sign-in, same lifetime, removed at sign-out) nobody
 * is signed in: answer "signed out" (401) without asking, so a signed-out visit does not put a failed request
 * in the browser's console on every page.
 */
export const meQueryOptions = queryOptions({
  queryKey: ME_QUERY_KEY,
  queryFn: ({ signal }) =>
    csrfToken() === ""
      ? Promise.reject(new ApiError(401, "unauthorized", "Not signed in."))
      : unwrap(api.GET("/api/v1/auth/me", { signal })),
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

/** Cache key of the authenticator set-up's mutations (their variables hold the password and codes, the start's
 * data the new secret). */
const TOTP_MUTATION_KEY = mutationKeys.totp;

/** Start (or restart) setting up an authenticator: a new pending secret, for the password (and the current
 * code when the account has an authenticator). The one in use keeps working until the new one is confirmed.
 * gcTime 0: the mutation (password, secret) leaves the cache as soon as no component shows it. */
export function useStartTotpEnrolment() {
  return useMutation({
    mutationKey: [...TOTP_MUTATION_KEY, "start"],
    mutationFn: (body: TotpEnrolIn) => unwrap(api.POST("/api/v1/auth/totp", { body })),
    gcTime: 0,
  });
}

/** Make the pending secret the account's authenticator, with a current code of it (204). */
export function useConfirmTotp() {
  return useMutation({
    mutationKey: [...TOTP_MUTATION_KEY, "confirm"],
    mutationFn: (code: string) => noContent(api.POST("/api/v1/auth/totp/confirm", { body: { code } })),
    gcTime: 0,
  });
}

/** Removes the set-up's mutations from the mutation cache now (reset the hooks first: a hook still holds its
 * mutation's last result). */
export function useForgetTotpMutations() {
  const queryClient = useQueryClient();
  return useCallback(() => {
    const cache = queryClient.getMutationCache();
    for (const mutation of cache.findAll({ mutationKey: TOTP_MUTATION_KEY })) cache.remove(mutation);
  }, [queryClient]);
}
