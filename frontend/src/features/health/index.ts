export { HealthPanel } from "./components/health-panel";
export { useHealth, getHealth, healthQueryOptions, type HealthOut } from "./api/get-health";
