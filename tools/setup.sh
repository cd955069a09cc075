#!/usr/bin/env bash
# Installs what aerograsp needs on a Debian 12 machine, then the package itself. Whatever is
# already there is skipped: Debian packages that are installed (apt-get update only runs when
# one is missing), Python packages that are installed, and the package when the installed one
# was built from the same sources (a stamp in build/); the package build itself is incremental.
#
#   tools/setup.sh                  run dependencies, then aerograsp          (tools/run_example.sh)
#   tools/setup.sh --test           the same plus the test dependencies and aerograsp[test]
#   tools/setup.sh [--test] --deps-only   only the Debian and Python dependencies
#   tools/setup.sh [--test] --package     only (re)install aerograsp (skipped when up to date)
#   tools/setup.sh ... --force      reinstall aerograsp even when the stamp says it is up to date
#
# Run dependencies (pip): numpy, PyYAML, pymavlink, matplotlib, tqdm; build tools:
# scikit-build-core, pybind11, cmake, ninja; test dependencies (extra `test`): pytest,
# dask[distributed], pyarrow. docs/install.md lists them with the Debian packages.
#
# Environment: AEROGRASP_PY_BUILD_DIR overrides scikit-build-core's build directory (default
# build/{wheel_tag}); AEROGRASP_CMAKE_DEFINES (space-separated NAME=VALUE) adds CMake
# definitions to the package build (tools/test.sh builds the C++ tests in the same build);
# AEROGRASP_JOBS the number of parallel compile jobs (default: nproc).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

do_deps=1
do_package=1
with_test=0
force=0
for arg in "$@"; do
    case "$arg" in
        --deps-only) do_package=0 ;;
        --package) do_deps=0 ;;
        --test) with_test=1 ;;
        --force) force=1 ;;
        *) echo "usage: $0 [--test] [--deps-only | --package] [--force]" >&2; exit 2 ;;
    esac
done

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
# Python packages: building the package, running it, testing it (keep in step with pyproject.toml).
BUILD_REQUIREMENTS=("scikit-build-core>=0.10" "pybind11>=2.11" "cmake>=3.18" ninja)
RUN_REQUIREMENTS=(numpy PyYAML pymavlink matplotlib tqdm)
TEST_REQUIREMENTS=("pytest>=7" "dask[distributed]" pyarrow)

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

# The requirements that are not installed (distribution name and version specifier checked).
missing_requirements() {
    python3 - "$@" <<'EOF'
import re, sys
from importlib import metadata

def satisfied(requirement: str) -> bool:
    name, op, version = re.match(r"([A-Za-z0-9_.-]+)(?:\[[^\]]*\])?\s*(>=)?\s*([0-9.]*)", requirement).groups()
    try:
        installed = metadata.version(name)
    except metadata.PackageNotFoundError:
        return False
    if not op:
        return True
    as_tuple = lambda v: tuple(int(x) for x in re.findall(r"\d+", v)[:3])
    return as_tuple(installed) >= as_tuple(version)

print(" ".join(r for r in sys.argv[1:] if not satisfied(r)))
EOF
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
    local wanted=("${BUILD_REQUIREMENTS[@]}" "${RUN_REQUIREMENTS[@]}")
    if [ "$with_test" -eq 1 ]; then
        wanted+=("${TEST_REQUIREMENTS[@]}")
    fi
    local missing
    missing="$(missing_requirements "${wanted[@]}")"
    if [ -z "$missing" ]; then
        log "Python dependencies already installed"
        return 0
    fi
    local requirements
    read -ra requirements <<< "$missing"  # split into words without glob expansion ("dask[distributed]")
    log "python3 -m pip install ${requirements[*]}"
    python3 -m pip install --disable-pip-version-check --root-user-action=ignore -q "${requirements[@]}"
}

# What the installed package is built from: its sources and the interpreter. (The test extra
# only adds dependencies, and tools/test.sh always reinstalls with --force, so neither counts.)
source_stamp() {
    {
        python3 -c 'import sys; print(sys.executable)'
        find CMakeLists.txt pyproject.toml cmake include src python -type f \
            ! -name '*.pyc' ! -path '*/__pycache__/*' -print0 | LC_ALL=C sort -z | xargs -0 sha256sum
    } | sha256sum | cut -d' ' -f1
}

STAMP=build/.setup-stamp

package_up_to_date() {
    [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$(source_stamp)" ] \
        && (cd / && python3 -c 'import aerograsp._core' >/dev/null 2>&1)
}

install_package() {
    if [ "$force" -eq 0 ] && package_up_to_date; then
        log "aerograsp is installed and up to date (built from these sources; --force reinstalls)"
        return 0
    fi
    allow_system_pip
    export CMAKE_BUILD_PARALLEL_LEVEL="${AEROGRASP_JOBS:-$(nproc)}"
    local config=()
    if [ -n "${AEROGRASP_PY_BUILD_DIR:-}" ]; then
        config+=(--config-settings="build-dir=${AEROGRASP_PY_BUILD_DIR}")
    fi
    local define
    for define in ${AEROGRASP_CMAKE_DEFINES:-}; do
        config+=(--config-settings="cmake.define.${define}")
    done
    local target="."
    if [ "$with_test" -eq 1 ]; then
        target=".[test]"
    fi
    log "python3 -m pip install --no-build-isolation $target"
    rm -f "$STAMP"
    python3 -m pip install --disable-pip-version-check --root-user-action=ignore --no-build-isolation \
        ${config[@]+"${config[@]}"} "$target"
    mkdir -p build
    source_stamp > "$STAMP"
}

if [ "$do_deps" -eq 1 ]; then
    install_deps
fi
if [ "$do_package" -eq 1 ]; then
    install_package
fi
log "done"
