// Minimal types for the parts of plotly.js-dist-min that GaitLab uses (the package ships no types).
declare module "plotly.js-dist-min" {
  export type Datum = number | string | null;

  export interface PlotData {
    type?: "scatter" | "bar";
    mode?: "lines" | "markers" | "lines+markers" | "text" | "none";
    name?: string;
    x: Datum[];
    y: Datum[];
    customdata?: Datum[];
    text?: string[] | string;
    hovertemplate?: string;
    hoverinfo?: string;
    showlegend?: boolean;
    legendgroup?: string;
    connectgaps?: boolean;
    yaxis?: string;
    error_y?: { type: "data"; array: (number | null)[]; visible: boolean };
    line?: { color?: string; width?: number; dash?: "solid" | "dash" | "dot" | "dashdot"; simplify?: boolean };
    marker?: {
      color?: string | string[];
      size?: number | number[];
      symbol?: string | string[];
      line?: { color?: string | string[]; width?: number };
    };
  }

  export interface Shape {
    type: "rect" | "line";
    xref?: string;
    yref?: string;
    x0: Datum;
    x1: Datum;
    y0: Datum;
    y1: Datum;
    fillcolor?: string;
    opacity?: number;
    layer?: "above" | "below";
    line?: { width?: number; color?: string; dash?: string };
  }

  export interface Axis {
    title?: { text: string };
    type?: "linear" | "date" | "category" | "log";
    rangemode?: "normal" | "tozero";
    automargin?: boolean;
    zeroline?: boolean;
    overlaying?: string;
    side?: "left" | "right";
    range?: Datum[];
    autorange?: boolean;
    dtick?: number | string;
    tickformat?: string;
    rangeslider?: { visible?: boolean; thickness?: number; range?: Datum[] };
  }

  export interface Layout {
    title?: { text: string };
    xaxis?: Axis;
    yaxis?: Axis;
    yaxis2?: Axis;
    shapes?: Shape[];
    height?: number;
    margin?: { l?: number; r?: number; t?: number; b?: number };
    legend?: {
      orientation?: "h" | "v";
      x?: number;
      y?: number;
      xanchor?: "auto" | "left" | "center" | "right";
      yanchor?: "auto" | "top" | "middle" | "bottom";
    };
    showlegend?: boolean;
    hovermode?: "closest" | "x" | "x unified" | false;
    font?: { family?: string; size?: number; color?: string };
    paper_bgcolor?: string;
    plot_bgcolor?: string;
    annotations?: { text: string; x: Datum; y: Datum; xref?: string; yref?: string; showarrow?: boolean }[];
  }

  export interface Config {
    responsive?: boolean;
    displaylogo?: boolean;
    displayModeBar?: boolean | "hover";
    modeBarButtonsToRemove?: string[];
  }

  export interface PlotMouseEvent {
    points: { curveNumber: number; pointNumber: number; customdata?: Datum; x: Datum; y: Datum }[];
  }

  export interface PlotlyHTMLElement extends HTMLElement {
    on(event: "plotly_click", handler: (event: PlotMouseEvent) => void): void;
    on(event: "plotly_relayout", handler: (event: Record<string, unknown>) => void): void;
    removeAllListeners?(event: string): void;
    data?: PlotData[];
  }

  export function react(
    root: HTMLElement,
    data: PlotData[],
    layout?: Layout,
    config?: Config,
  ): Promise<PlotlyHTMLElement>;
  export function purge(root: HTMLElement): void;

  const Plotly: { react: typeof react; purge: typeof purge };
  export default Plotly;
}
