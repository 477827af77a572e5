#!/usr/bin/env bash
# Starts Lighting Lab (set-up included).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if .venv/bin/lightlab serve --help >/dev/null 2>&1; then
  exec .venv/bin/lightlab serve "$@"
fi
# Until the service lands: render the demo scene with both renderers and compare them.
mkdir -p artifacts/demo
.venv/bin/lightlab render examples/demo.json -o artifacts/demo/reference.png
.venv/bin/lightlab render examples/demo.json -o artifacts/demo/opengl.png --renderer opengl
.venv/bin/lightlab compare artifacts/demo/reference.png artifacts/demo/opengl.png --scene examples/demo.json \
  --heatmap artifacts/demo/heatmap.png
echo "start: images in artifacts/demo/"
