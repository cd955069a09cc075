#!/usr/bin/env bash
# THE test command: installs what is missing (tools/setup.sh --test), then builds the Python
# package and the C++ tests in ONE CMake build (warnings as errors; the core is compiled
# once for both), installs the package, runs ctest in that build and pytest.
# Exits non-zero when anything fails; ctest and pytest both run so that one report shows all.
#
# Environment: AEROGRASP_BUILD_DIR (default build/test) is the shared CMake build directory;
# AEROGRASP_JOBS (default: nproc) the number of parallel jobs.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${AEROGRASP_BUILD_DIR:-build/test}"
jobs="${AEROGRASP_JOBS:-$(nproc)}"

tools/setup.sh --test --deps-only

# cmake and ninja may come from pip into a directory that is not on PATH yet.
scripts_dir="$(python3 -c 'import sysconfig; print(sysconfig.get_path("scripts"))')"
PATH="$PATH:$scripts_dir"
hash -r

failed=()
echo "[test] build the core, the Python extension and the C++ tests in $build_dir, install the package"
if AEROGRASP_PY_BUILD_DIR="$build_dir" AEROGRASP_JOBS="$jobs" \
    AEROGRASP_CMAKE_DEFINES="AEROGRASP_BUILD_TESTS=ON AEROGRASP_WERROR=ON AEROGRASP_INSTALL=ON" \
    tools/setup.sh --test --package --force; then
    echo "[test] ctest"
    (cd "$build_dir" && ctest --output-on-failure -j "$jobs") || failed+=(ctest)
    echo "[test] pytest"
    python3 -m pytest -q tests/python || failed+=(pytest)
else
    failed+=("build and install")
fi

if [ "${#failed[@]}" -ne 0 ]; then
    echo "[test] FAILED: ${failed[*]}" >&2
    exit 1
fi
echo "[test] all passed"
