#!/usr/bin/env bash
# Front-end speed in a real browser (Debian's chromium): the dashboard's end-to-end flow with its time budgets
# enforced — the patient page usable within 1.5 s, a 10-minute session's four charts drawn within 1 s — and the
# timings printed ("e2e timings: {...}"). `make e2e` runs the same flow without enforcing them.
#
#     make install frontend/dist/index.html && bash bench/browser.sh
set -euo pipefail
cd "$(dirname "$0")/../frontend"
GAITLAB_E2E_BUDGETS=1 exec node --test --test-concurrency=1 e2e/dashboard.e2e.mjs
