#!/usr/bin/env bash
# The README's main job: installs what is missing and the package (tools/setup.sh), then
# plans the shipped example (a) of the paper's Sec. V into out/paper_a (trajectory.csv,
# plan.json). Extra arguments go to `aerograsp plan`.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

tools/setup.sh

# pip may put the console script in a directory that is not on PATH.
scripts_dir="$(python3 -c 'import sysconfig; print(sysconfig.get_path("scripts"))')"
PATH="$PATH:$scripts_dir"
hash -r

exec aerograsp plan examples/paper_a.yaml -o out/paper_a "$@"
