#!/usr/bin/env bash
# The README's main job: installs what is missing to run aerograsp (tools/setup.sh: Debian
# packages, the run dependencies, the package; each skipped when already there), then plans
# the shipped example (a) of the paper's Sec. V into out/paper_a: trajectory.csv, plan.json
# and fig_plan.png, a figure of the plan. Extra arguments go to `aerograsp plan`.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

tools/setup.sh

# pip may put the console script in a directory that is not on PATH.
scripts_dir="$(python3 -c 'import sysconfig; print(sysconfig.get_path("scripts"))')"
on_path=1
command -v aerograsp >/dev/null 2>&1 || on_path=0
PATH="$PATH:$scripts_dir"
hash -r

aerograsp plan examples/paper_a.yaml -o out/paper_a --figure "$@"
cat <<'NEXT'
Wrote out/paper_a/plan.json, out/paper_a/trajectory.csv and the figure out/paper_a/fig_plan.png.
Next: fly this plan in the closed-loop simulation (figures and grasp errors in out/sim_a):
  aerograsp simulate examples/paper_a.yaml -o out/sim_a
NEXT
if [ "$on_path" -eq 0 ]; then
    echo "  (the aerograsp command is in $scripts_dir: add that directory to PATH)"
fi
