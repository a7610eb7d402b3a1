#!/usr/bin/env bash
# Idempotent set-up for a fresh Debian machine with Python 3.11: the system library Open3D needs,
# a virtual environment in .venv, and the project in it at the locked versions (requirements/*.lock,
# the versions the results were measured with).
#   bash scripts/bootstrap.sh         what a mission needs
#   bash scripts/bootstrap.sh --dev   also the tests, docs, benchmarks, viewers and Debian's Chromium
# Quiet unless something fails; then the failing step's output is shown.
set -euo pipefail
cd "$(dirname "$0")/.."
UV_VERSION=0.13.15
mode=mission
case "${1:-}" in
    "") ;;
    --dev) mode=dev ;;
    *) echo "usage: bash scripts/bootstrap.sh [--dev]" >&2; exit 2 ;;
esac

log=$(mktemp); warm=""; trap 'rm -rf "$log" ${warm:+"$warm"}' EXIT
step() {  # step "what" command...: run quietly, show the output only on failure
    if ! "${@:2}" >"$log" 2>&1; then
        echo "bootstrap: $1 failed:" >&2; cat "$log" >&2; exit 1
    fi
}
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
apt_install() { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "$@"; }

if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then
    echo "bootstrap: installing libusb-1.0 (Open3D needs it)"
    step "apt-get install libusb-1.0-0" apt_install libusb-1.0-0
fi
# Debian's Chromium for the report's browser test (playwright drives it; it never downloads a browser)
if [ "$mode" = dev ] && [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null; then
    echo "bootstrap: installing Debian's Chromium (for the report's browser test)"
    step "apt-get install chromium" apt_install chromium chromium-driver
fi

PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null || PY=python3
[ -x .venv/bin/python ] || step "creating .venv" "$PY" -m venv .venv
[ -x .venv/bin/uv ] && .venv/bin/uv --version | grep -q " $UV_VERSION" ||
    step "installing uv" .venv/bin/python -m pip install -q --disable-pip-version-check "uv==$UV_VERSION"

# A dev install is a superset of a mission install: keep it when asked for the smaller one.
stamp=.venv/.entromap-installed
[ "$mode" = mission ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = dev ] && mode=dev
lock=requirements/$mode.lock
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$mode" ] || [ "$lock" -nt "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "bootstrap: installing entromap and its locked dependencies ($lock) into .venv"
    export VIRTUAL_ENV="$PWD/.venv"
    # bytecode compiled now: a shell with PYTHONDONTWRITEBYTECODE (CI's) would otherwise recompile
    # every imported module from source in every process, seconds per command and per test worker
    step "installing $lock" .venv/bin/uv pip install -q --compile-bytecode -r "$lock"
    step "installing entromap" .venv/bin/uv pip install -q --no-deps -e .
    step "compiling entromap's bytecode" .venv/bin/python -m compileall -q entromap labsim cli benchmarks
    # numba compiles a kernel at its first call and caches it beside its source: two short missions
    # (from one door, so the robots see each other) and a scan too wide for a dense count compile
    # the kernels now, once, not in the first command or test run of the checkout
    echo "bootstrap: compiling entromap's kernels (two short missions, a scan and the flag widths, under a minute)"
    warm=$(mktemp -d)
    step "compiling the kernels (a ray-cast mission)" .venv/bin/entromap mission --world lab --robots 2 \
        --sensor raycast --max-time 20 --deploy entrance --out "$warm/raycast"
    # the paper's method on the paper's straight paths (eq. 30): the planned ones compile above
    printf '[explore]\npath = "straight"\n' > "$warm/straight.toml"
    step "compiling the kernels (a stereo mission of the paper's method)" .venv/bin/entromap mission \
        --config "$warm/straight.toml" --world lab --robots 1 --max-time 5 --strategy coordinated --out "$warm/stereo"
    printf 'NODE 0 0 0 0 0 0\n60 0 0\n0 60 0\n0 0 60\n' > "$warm/wide.graph"
    step "compiling the kernels (a scan's integration)" \
        .venv/bin/entromap integrate "$warm/wide.graph" --out "$warm/wide.npz" --quiet
    step "compiling the kernels (the body flags of larger teams)" .venv/bin/python scripts/warm_flags.py
    rm -rf "$warm"
    if [ "$mode" = dev ]; then
        # pytest rewrites each test module's asserts at import and caches the result as bytecode, which
        # PYTHONDONTWRITEBYTECODE forbids: rewritten once now, not in every test run and every worker
        step "caching the tests' rewritten bytecode" env -u PYTHONDONTWRITEBYTECODE \
            .venv/bin/python -m pytest --collect-only -q -n 0 -p no:cacheprovider
    fi
    echo "$mode" > "$stamp"
fi
