import { useMemo } from "react";
import { Chart, type ChartProps } from "./chart";

/** Time series drawn as lines (tilt, bias). Same props as Chart; units are required on both axes. */
export function LineChart(props: ChartProps) {
  const data = useMemo(
    () => props.data.map((t) => ({ type: "scatter" as const, mode: "lines" as const, ...t })),
    [props.data],
  );
  return <Chart {...props} data={data} />;
}

/** Points (steps, visits), optionally joined by lines (`mode` on the trace). */
export function ScatterChart(props: ChartProps) {
  const data = useMemo(
    () => props.data.map((t) => ({ type: "scatter" as const, mode: "markers" as const, ...t })),
    [props.data],
  );
  return <Chart {...props} data={data} />;
}
