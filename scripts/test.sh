#!/usr/bin/env bash
# Runs every test and check of Lighting Lab (set-up included): linters, type checkers, the
# frontend's checks and build, and pytest (which also drives headless Chromium and Mesa).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

echo "== ruff"
.venv/bin/ruff check backend tests scripts
echo "== mypy"
.venv/bin/mypy
if [ -f package.json ]; then
  echo "== frontend: typecheck, lint, unit tests, build"
  npm run --silent check
  npm run --silent build
fi
if [ -f scripts/postgres.sh ]; then
  # A real PostgreSQL server on loopback for the service's persistence tests.
  # shellcheck source=/dev/null
  source scripts/postgres.sh
fi
echo "== pytest"
.venv/bin/python -m pytest -n 2 -p no:cacheprovider "$@"
