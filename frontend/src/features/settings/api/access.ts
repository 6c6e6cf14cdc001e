import { useCallback } from "react";
import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { api, unwrap, type Schemas } from "@/api/client";
import { mutationKeys, queryKeys } from "@/api/query-keys";

export type ClinicUser = Schemas["UserOut"];
export type ApiClientInfo = Schemas["ApiClientOut"];

const USERS = queryKeys.settings.users;
const CLIENTS = queryKeys.settings.apiClients;

/** The clinic's users (admins only: the API answers 403 to anyone else). */
export function useClinicUsers() {
  return useQuery({
    queryKey: USERS,
    queryFn: ({ signal }) => unwrap(api.GET("/api/v1/users", { signal })),
  });
}

export function useApiClients() {
  return useQuery({
    queryKey: CLIENTS,
    queryFn: ({ signal }) => unwrap(api.GET("/api/v1/api-clients", { signal })),
  });
}

export type UserAction = "deactivate" | "reactivate" | "totp-reset";

/** Deactivate or reactivate a user, or reset their TOTP (each audited by the back end). */
export function useUserAction() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: ({ userId, action }: { userId: string; action: UserAction }) => {
      const params = { params: { path: { user_id: userId } } };
      if (action === "deactivate") return unwrap(api.POST("/api/v1/users/{user_id}/deactivate", params));
      if (action === "reactivate") return unwrap(api.POST("/api/v1/users/{user_id}/reactivate", params));
      return unwrap(api.POST("/api/v1/users/{user_id}/totp-reset", params));
    },
    onSuccess: () => queryClient.invalidateQueries({ queryKey: USERS }),
  });
}

/** Revoke an EHR client: its secret and every token it holds stop working at once. */
export function useRevokeApiClient() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (apiClientId: string) =>
      unwrap(
        api.POST("/api/v1/api-clients/{api_client_id}/revoke", {
          params: { path: { api_client_id: apiClientId } },
        }),
      ),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: CLIENTS }),
  });
}

export type NewUser = Schemas["UserIn"];
export type NewApiClient = Schemas["ApiClientIn"];
export type CreatedApiClient = Schemas["ApiClientCreated"];

/** Cache key of the mutations that carry a secret: a new user's first password (in the variables) and a new
 * EHR client's secret (in the data). */
const SECRET_MUTATION_KEY = mutationKeys.accessSecrets;

/** Create a user of the admin's clinic (they sign in with the e-mail and password given here).
 * gcTime 0: the mutation (its first password) leaves the cache as soon as no component shows it. */
export function useCreateUser() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationKey: [...SECRET_MUTATION_KEY, "user"],
    mutationFn: (body: NewUser) => unwrap(api.POST("/api/v1/users", { body })),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: USERS }),
    gcTime: 0,
  });
}

/** Register an EHR client: the answer carries its secret, shown once (only its hash is stored).
 * gcTime 0: the mutation (the secret) leaves the cache as soon as no component shows it. */
export function useCreateApiClient() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationKey: [...SECRET_MUTATION_KEY, "api-client"],
    mutationFn: (body: NewApiClient) => unwrap(api.POST("/api/v1/api-clients", { body })),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: CLIENTS }),
    gcTime: 0,
  });
}

/** Removes the user and EHR-client creations from the mutation cache now (reset the hooks first: a hook still
 * holds its mutation's last result). */
export function useForgetAccessSecrets() {
  const queryClient = useQueryClient();
  return useCallback(() => {
    const cache = queryClient.getMutationCache();
    for (const mutation of cache.findAll({ mutationKey: SECRET_MUTATION_KEY })) cache.remove(mutation);
  }, [queryClient]);
}
