#!/usr/bin/env bash
# Idempotent set-up for a fresh Debian machine with Python 3.11: the system
# library Open3D needs, a virtual environment in .venv, and the project in it.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then
    $SUDO apt-get update -qq && $SUDO apt-get install -y -qq libusb-1.0-0 >/dev/null
fi
# Debian's Chromium for the report's browser test (playwright drives it; it never downloads a browser)
if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null; then
    $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium chromium-driver >/dev/null
fi
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null || PY=python3
if [ ! -x .venv/bin/python ]; then
    "$PY" -m venv .venv
fi
stamp=.venv/.entromap-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    .venv/bin/python -m pip install -q --upgrade pip
    .venv/bin/python -m pip install -q -e ".[test,bench,octomap,viz]"
    touch "$stamp"
fi
