#!/usr/bin/env bash
# Installs everything aerograsp needs on a Debian 12 machine, then the package itself.
# Idempotent: what is already there is not installed again (apt-get update is skipped when
# every Debian package is present), and the package build is incremental (build/<wheel tag>).
#
#   tools/setup.sh              Debian packages, Python packages, then aerograsp (.[test])
#   tools/setup.sh --deps-only  only the Debian and Python dependencies
#   tools/setup.sh --package    only (re)install aerograsp (.[test])
#
# Environment: AEROGRASP_PY_BUILD_DIR overrides scikit-build-core's build directory (default
# build/{wheel_tag}); AEROGRASP_JOBS the number of parallel compile jobs (default: nproc).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

do_deps=1
do_package=1
case "${1:-}" in
    "") ;;
    --deps-only) do_package=0 ;;
    --package) do_deps=0 ;;
    *) echo "usage: $0 [--deps-only | --package]" >&2; exit 2 ;;
esac

log() { echo "[setup] $*"; }

as_root() {
    if [ "$(id -u)" -eq 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo "$@"
    else
        echo "[setup] need root (or sudo) for: $*" >&2
        exit 1
    fi
}

is_installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

apt_install() {
    local missing=()
    local pkg
    for pkg in "$@"; do
        is_installed "$pkg" || missing+=("$pkg")
    done
    if [ "${#missing[@]}" -eq 0 ]; then
        return 0
    fi
    log "apt-get install ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    as_root apt-get update -qq
    as_root apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# Debian packages of the C++ core and its tests.
APT_PACKAGES=(g++ make pkg-config libeigen3-dev libnlopt-cxx-dev libnlopt-dev libboost-dev catch2)

python_ok() { command -v python3 >/dev/null 2>&1 && python3 -m pip --version >/dev/null 2>&1; }

python_headers_ok() {
    python3 - <<'EOF'
import os, sys, sysconfig
sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")) else 1)
EOF
}

# Debian's own python3 refuses pip installs outside a venv (PEP 668) unless told otherwise;
# a pyenv or venv Python is not affected.
allow_system_pip() {
    if python3 - <<'EOF'
import os, sys, sysconfig
marker = os.path.join(sysconfig.get_paths()["stdlib"], "EXTERNALLY-MANAGED")
sys.exit(0 if sys.prefix == sys.base_prefix and os.path.exists(marker) else 1)
EOF
    then
        export PIP_BREAK_SYSTEM_PACKAGES=1
    fi
}

install_deps() {
    local packages=("${APT_PACKAGES[@]}")
    # A machine without a usable Python gets Debian's, with pip and the headers.
    if ! python_ok; then
        packages+=(python3 python3-pip python3-venv python3-dev)
    elif ! python_headers_ok && [ "$(command -v python3)" = /usr/bin/python3 ]; then
        packages+=(python3-dev)
    fi
    apt_install "${packages[@]}"

    allow_system_pip

    # Build tools of the Python package (installed here so that the package builds without
    # an isolated environment, incrementally), and its runtime and test dependencies.
    log "python3 -m pip install build and test dependencies"
    python3 -m pip install --disable-pip-version-check --root-user-action=ignore -q \
        "scikit-build-core>=0.10" "pybind11>=2.11" "cmake>=3.18" ninja \
        numpy PyYAML "pytest>=7" matplotlib rich tqdm pymavlink
}

install_package() {
    allow_system_pip
    export CMAKE_BUILD_PARALLEL_LEVEL="${AEROGRASP_JOBS:-$(nproc)}"
    local config=()
    if [ -n "${AEROGRASP_PY_BUILD_DIR:-}" ]; then
        config=(--config-settings="build-dir=${AEROGRASP_PY_BUILD_DIR}")
    fi
    log "python3 -m pip install --no-build-isolation .[test]"
    python3 -m pip install --disable-pip-version-check --root-user-action=ignore --no-build-isolation \
        ${config[@]+"${config[@]}"} ".[test]"
}

if [ "$do_deps" -eq 1 ]; then
    install_deps
fi
if [ "$do_package" -eq 1 ]; then
    install_package
fi
log "done"
