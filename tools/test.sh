#!/usr/bin/env bash
# THE test command: installs what is missing (tools/setup.sh), builds the C++ core and its
# tests with warnings as errors, runs ctest, installs the Python package and runs pytest.
# Exits non-zero when anything fails; every stage still runs so that one report shows all.
#
# Environment: AEROGRASP_BUILD_DIR (default build) is the CMake build directory;
# AEROGRASP_JOBS (default: nproc) the number of parallel jobs; AEROGRASP_PY_BUILD_DIR is
# passed on to tools/setup.sh.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${AEROGRASP_BUILD_DIR:-build}"
jobs="${AEROGRASP_JOBS:-$(nproc)}"

tools/setup.sh --deps-only

# cmake and ninja may come from pip into a directory that is not on PATH yet.
scripts_dir="$(python3 -c 'import sysconfig; print(sysconfig.get_path("scripts"))')"
PATH="$PATH:$scripts_dir"
hash -r

generator=()
if [ ! -f "$build_dir/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
    generator=(-G Ninja)
fi

failed=()
echo "[test] configure and build the C++ core in $build_dir"
if cmake -S . -B "$build_dir" ${generator[@]+"${generator[@]}"} \
        -DCMAKE_BUILD_TYPE=Release -DAEROGRASP_WERROR=ON -DAEROGRASP_BUILD_TESTS=ON \
    && cmake --build "$build_dir" -j "$jobs"; then
    echo "[test] ctest"
    (cd "$build_dir" && ctest --output-on-failure -j "$jobs") || failed+=(ctest)
else
    failed+=("C++ build")
fi

echo "[test] install the Python package"
if tools/setup.sh --package; then
    echo "[test] pytest"
    python3 -m pytest -q -rs tests/python || failed+=(pytest)  # -rs: one line per skip (a SITL not found)
else
    failed+=("Python package install")
fi

if [ "${#failed[@]}" -ne 0 ]; then
    echo "[test] FAILED: ${failed[*]}" >&2
    exit 1
fi
echo "[test] all passed"
