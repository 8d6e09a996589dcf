// ESLint flat config for the dashboard's ES modules (web/) and their in-browser unit tests
// (tests/browser/js/). Run from the repository root by tests/lint_js.sh:
//   tools/js/node_modules/.bin/eslint -c tools/js/eslint.config.js web tests/browser/js
// The size limits keep every module and function small enough to read in one go.
import js from "@eslint/js";

// what the dashboard may touch in the browser (no globals of its own: modules import)
const BROWSER = Object.fromEntries([
  "window", "document", "location", "history", "sessionStorage", "fetch", "WebSocket",
  "performance", "requestAnimationFrame", "setTimeout", "clearTimeout", "setInterval",
  "clearInterval", "console", "ImageData", "URL", "Event",
].map((name) => [name, "readonly"]));

export default [
  js.configs.recommended,
  {
    files: ["web/**/*.js", "tests/browser/js/**/*.js"],
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: BROWSER },
    rules: {
      "no-var": "error",
      "prefer-const": "error",
      eqeqeq: ["error", "always"],
      "no-shadow": "error",
      "no-implicit-globals": "error",
      "no-unused-vars": ["error", { argsIgnorePattern: "^_" }],
      "max-lines": ["error", { max: 300, skipBlankLines: true, skipComments: true }],
      "max-lines-per-function": ["error", { max: 50, skipBlankLines: true, skipComments: true }],
      "max-depth": ["error", 4],
      "max-len": ["error", { code: 110, ignoreStrings: true, ignoreTemplateLiterals: true }],
    },
  },
];
