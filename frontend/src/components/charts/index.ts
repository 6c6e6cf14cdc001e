export { Chart, type AxisTitle, type ChartPoint, type ChartProps } from "./chart";
export { LineChart, ScatterChart } from "./charts";
export { FLAG_COLOR, SEGMENT_COLORS, SIDE_COLORS, seriesColor } from "./colors";
export { plotlyLines, plotlySafeData, plotlyText } from "./plotly-text";
export { trendTraces } from "./trend-traces";
