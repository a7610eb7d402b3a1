#!/usr/bin/env bash
# The test suite on a fresh machine: set-up with the tests' extras, the fast loop first
# (stop there on a failure), then the whole-mission scenario tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh --dev
.venv/bin/python -m pytest -q -m "not slow"
.venv/bin/python -m pytest -q -m slow
