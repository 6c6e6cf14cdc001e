import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { api, noContent, unwrap, type Schemas } from "@/api/client";
import { queryKeys } from "@/api/query-keys";

export type SensorAssignment = Schemas["SensorAssignmentOut"];
export type ColumnTemplate = Schemas["ColumnTemplateOut"];
export type ColumnTemplateIn = Schemas["ColumnTemplateIn"];

const SENSORS = queryKeys.settings.sensors;
const TEMPLATES = queryKeys.settings.columnTemplates;

export function useSensorAssignments() {
  return useQuery({
    queryKey: SENSORS,
    queryFn: ({ signal }) => unwrap(api.GET("/api/v1/settings/sensors", { signal })),
  });
}

export function usePutSensor() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: ({ deviceId, location }: { deviceId: string; location: string }) =>
      unwrap(
        api.PUT("/api/v1/settings/sensors/{device_id}", {
          params: { path: { device_id: deviceId } },
          body: { location },
        }),
      ),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: SENSORS }),
  });
}

export function useDeleteSensor() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (deviceId: string) =>
      noContent(api.DELETE("/api/v1/settings/sensors/{device_id}", { params: { path: { device_id: deviceId } } })),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: SENSORS }),
  });
}

/** The clinic's saved column mappings (the settings card, and the upload's choice for wide CSV files). */
export function useColumnTemplates() {
  return useQuery({
    queryKey: TEMPLATES,
    queryFn: ({ signal }) => unwrap(api.GET("/api/v1/settings/column-templates", { signal })),
  });
}

export function useCreateTemplate() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (body: ColumnTemplateIn) => unwrap(api.POST("/api/v1/settings/column-templates", { body })),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: TEMPLATES }),
  });
}

export function useDeleteTemplate() {
  const queryClient = useQueryClient();
  return useMutation({
    mutationFn: (templateId: string) =>
      noContent(
        api.DELETE("/api/v1/settings/column-templates/{template_id}", {
          params: { path: { template_id: templateId } },
        }),
      ),
    onSuccess: () => queryClient.invalidateQueries({ queryKey: TEMPLATES }),
  });
}
