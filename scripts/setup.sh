#!/usr/bin/env bash
# Installs everything Lighting Lab needs on a fresh Debian machine of this kind; safe to run again.
# Debian packages (as root, via apt-get), the Python virtual environment in .venv and its
# packages (pinned by requirements.lock), and the frontend's npm packages.
set -euo pipefail
cd "$(dirname "$0")/.."

# libosmesa6-dev, libglu1-mesa-dev, freeglut3-dev and gcc build the OpenGL programs `lightlab code` writes
# haproxy is the load balancer of the replica tests (tests/replicas, scripts/topology.py run it on loopback)
DEBIAN_PACKAGES=(libosmesa6 chromium fonts-dejavu-core libosmesa6-dev libglu1-mesa-dev freeglut3-dev gcc libc6-dev
                 haproxy)
# The machine's own Python and Node.js are used; Debian's stand in where they are missing.
python3 -c "import ensurepip" 2>/dev/null || DEBIAN_PACKAGES+=(python3 python3-venv)
command -v npm >/dev/null 2>&1 || DEBIAN_PACKAGES+=(nodejs npm)

missing=()
for pkg in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
stamp=.venv/.lightlab-installed
has_pyrender() { .venv/bin/python -c "import importlib.util, sys; sys.exit(importlib.util.find_spec('pyrender') is None)"; }
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ] || [ requirements.lock -nt "$stamp" ] || ! has_pyrender; then
  echo "setup: installing Python packages"
  .venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
  .venv/bin/python -m pip install -q --disable-pip-version-check -c requirements.lock -e ".[dev,pbr]"
  # pyrender (the "then and now" renderer) without its PyOpenGL==3.1.0 pin, which lacks OSMesa support:
  # it runs on the PyOpenGL >= 3.1.7 above; what else it imports is the `pbr` extra
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -c requirements.lock pyrender
  touch "$stamp"
fi

npm_stamp=node_modules/.lightlab-installed  # written only after a complete install
if [ -f package.json ] && { [ ! -f "$npm_stamp" ] || [ package-lock.json -nt "$npm_stamp" ]; }; then
  echo "setup: installing npm packages"
  npm ci --no-audit --no-fund --loglevel=error
  touch "$npm_stamp"
fi
