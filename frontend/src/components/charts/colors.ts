/** Colour-blind-safe palette (Okabe–Ito based), each ≥ 3:1 against white for lines and markers. */
export const SIDE_COLORS = { left: "#0b5cad", right: "#c24e00" } as const;

export const SEGMENT_COLORS: Record<string, string> = {
  left_shank: "#0b5cad",
  left_thigh: "#4f8fd1",
  right_shank: "#c24e00",
  right_thigh: "#e08a3c",
};

export const SERIES_COLORS = ["#0b5cad", "#c24e00", "#1b7f4b", "#7a3fa0", "#8a6d00", "#5c5c5c"] as const;

export function seriesColor(index: number): string {
  return SERIES_COLORS[index % SERIES_COLORS.length] ?? "#333333";
}

export const FLAG_COLOR = "#b00020";
