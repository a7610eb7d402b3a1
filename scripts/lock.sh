#!/usr/bin/env bash
# Re-lock: the versions installed in .venv -- the ones the results and the behaviour pin were
# measured with -- become requirements/mission.lock (what a mission needs) and
# requirements/dev.lock (all extras: tests, docs, benchmarks, viewers).
# To move to newer releases: upgrade .venv, re-run the suite, re-pin, then run this.
set -euo pipefail
cd "$(dirname "$0")/.."
installed=$(mktemp); trap 'rm -f "$installed"' EXIT
.venv/bin/python -m pip freeze --exclude-editable --disable-pip-version-check | grep -v '^-e' > "$installed"
for lock in mission dev; do
    extras=(); [ "$lock" = dev ] && extras=(--all-extras)
    { echo "# entromap's lock ($lock): written by scripts/lock.sh from the versions installed in .venv"
      .venv/bin/uv pip compile -q pyproject.toml "${extras[@]}" --python .venv/bin/python \
          --constraint "$installed" --no-annotate --no-header
    } > "requirements/$lock.lock.tmp"
    mv "requirements/$lock.lock.tmp" "requirements/$lock.lock"
done
