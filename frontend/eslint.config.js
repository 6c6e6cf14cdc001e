import { readdirSync } from "node:fs";
import js from "@eslint/js";
import { defineConfig } from "eslint/config";
import jsxA11y from "eslint-plugin-jsx-a11y";
import reactHooks from "eslint-plugin-react-hooks";
import globals from "globals";
import tseslint from "typescript-eslint";

// Boundaries, in the spirit of bulletproof-react (eslint's own no-restricted-imports; eslint-plugin-import and
// eslint-plugin-boundaries are not installed). app/ composes features; a feature uses another only through its
// public face, `@/features/<name>` (its index.ts), never its files; inside a feature, relative imports, none of
// which climbs out of it; components/, lib/, api/ and types/ (the shared layers) import no feature and not app/.
const FEATURES = readdirSync(new URL("./src/features", import.meta.url), { withFileTypes: true })
  .filter((entry) => entry.isDirectory())
  .map((entry) => entry.name);
const NO_APP = { regex: "^(@/|(\\.\\./)+)app(/|$)", message: "Only main.tsx and app/ itself import app/." };
const featureBoundaries = FEATURES.flatMap((name) =>
  // one block per depth of the file in its feature, where `depth` times "../" leaves it (the last block, for
  // depth 4 and deeper, is stricter than needed below depth 4)
  [1, 2, 3, 4].map((depth) => ({
    files: [`src/features/${name}/${"*/".repeat(depth - 1)}${depth === 4 ? "**/" : ""}*.{ts,tsx}`],
    rules: {
      "no-restricted-imports": [
        "error",
        {
          patterns: [
            {
              regex: `^@/features/(?!${name}/)[^/]+/`,
              message: `Another feature's internals: import its public face (@/features/<name>, its index.ts), or move the shared code to components/ or lib/.`,
            },
            {
              regex: `^@/features/${name}(/|$)`,
              message: `Inside features/${name}, import its own files by relative path (not through its public face).`,
            },
            {
              regex: `^(\\.\\./){${String(depth)}}`,
              message: `This relative import leaves features/${name}: import another feature's public face (@/features/<name>), or shared code with @/.`,
            },
            NO_APP,
          ],
        },
      ],
    },
  })),
);
const sharedBoundaries = {
  files: ["src/{components,lib,api,types}/**/*.{ts,tsx}"],
  rules: {
    "no-restricted-imports": [
      "error",
      {
        patterns: [
          {
            regex: "^(@/|(\\.\\./)+)features(/|$)",
            message: "components/, lib/, api/ and types/ are shared: they import no feature (move the shared code here instead).",
          },
          NO_APP,
        ],
      },
    ],
  },
};

export default defineConfig(
  { ignores: ["dist/", "coverage/", "node_modules/", "src/api/schema.d.ts"] },
  {
    files: ["**/*.{ts,tsx}"],
    extends: [
      js.configs.recommended,
      tseslint.configs.strictTypeChecked,
      tseslint.configs.stylisticTypeChecked,
      reactHooks.configs.flat.recommended,
      jsxA11y.flatConfigs.strict,
    ],
    languageOptions: {
      ecmaVersion: 2022,
      globals: globals.browser,
      parserOptions: {
        projectService: true,
        tsconfigRootDir: import.meta.dirname,
      },
    },
    rules: {
      "@typescript-eslint/consistent-type-imports": ["error", { fixStyle: "inline-type-imports" }],
      "@typescript-eslint/restrict-template-expressions": ["error", { allowNumber: true }],
      "@typescript-eslint/no-confusing-void-expression": ["error", { ignoreArrowShorthand: true }],
    },
  },
  ...featureBoundaries,
  sharedBoundaries,
  {
    files: ["**/*.{js,mjs}"],
    extends: [js.configs.recommended],
    languageOptions: {
      ecmaVersion: 2022,
      sourceType: "module",
      globals: globals.node,
    },
  },
);
