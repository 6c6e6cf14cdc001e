import { useEffect } from "react";
import { HealthPanel } from "@/features/health";

export function HomeRoute() {
  useEffect(() => {
    document.title = "Overview · GaitLab";
  }, []);

  return (
    <>
      <h1>Overview</h1>
      <HealthPanel />
    </>
  );
}
