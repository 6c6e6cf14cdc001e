/// <reference types="vitest/config" />
import { fileURLToPath, URL } from "node:url";
import react from "@vitejs/plugin-react";
import { defineConfig } from "vite";

// The FastAPI back end serves the built files at "/" and the API under "/api".
// In development, Vite proxies /api to the local back end.
const apiTarget = process.env.GAITLAB_API_URL ?? "http://127.0.0.1:8000";

export default defineConfig({
  plugins: [react()],
  resolve: {
    alias: { "@": fileURLToPath(new URL("./src", import.meta.url)) },
  },
  server: {
    proxy: {
      "/api": { target: apiTarget, changeOrigin: false },
    },
  },
  preview: {
    proxy: {
      "/api": { target: apiTarget, changeOrigin: false },
    },
  },
  build: {
    outDir: "dist",
    emptyOutDir: true,
    // scripts/check-size.mjs reads the manifest to find the entry chunk.
    manifest: true,
    sourcemap: false,
    reportCompressedSize: true,
    // plotly.js is its own lazily loaded chunk (~1.4 MB gzip); scripts/check-size.mjs budgets the main one.
    chunkSizeWarningLimit: 5000,
  },
  test: {
    environment: "jsdom",
    setupFiles: ["./src/testing/setup.ts"],
    include: ["src/**/*.test.{ts,tsx}"],
    css: false,
    restoreMocks: true,
    unstubGlobals: true,
    // A slow or shared CI machine (2 cores, a build beside it) takes several seconds for one form test.
    testTimeout: 20_000,
  },
});
