#!/usr/bin/env bash
# Starts Lighting Lab (set-up included): builds the browser app and serves the lab at
# http://127.0.0.1:8000 (options are passed to `lightlab serve`, e.g. --port 8080).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
npm run --silent build
exec .venv/bin/lightlab serve "$@"
