#!/usr/bin/env bash
# Re-measures the table of closed-loop grasp errors of docs/simulation.md: both paper
# examples, planned with rotor-speed margin 0 and 0.1, flown nominally and with a 5 %
# heavier or lighter vehicle, 20 ms motor lag and the default sensor noise (seed 7).
# Prints one markdown row per run. Needs the installed package (tools/setup.sh).
#
#   tools/simulation_table.sh [OUTDIR]     (default: out/simulation_table)
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/simulation_table}"
mismatch=(--motor-lag 0.02 --noise --seed 7)

run() {  # run NAME EXAMPLE MARGIN [FLAGS...]
    local name="$1" example="$2" margin="$3"
    shift 3
    aerograsp simulate "examples/${example}.yaml" -o "${out}/${name}" -q --no-figures \
        --rotor-speed-margin "${margin}" "$@"
}

for example in paper_a paper_b; do
    for margin in 0 0.1; do
        run "${example}_m${margin}_nominal" "${example}" "${margin}"
        for scale in 1.05 0.95; do
            run "${example}_m${margin}_${scale}" "${example}" "${margin}" --mass-scale "${scale}" "${mismatch[@]}"
        done
    done
done

python3 - "${out}" <<'PY'
import json, sys
from pathlib import Path

out = Path(sys.argv[1])
print("| example | rotor margin | plan total time [s] | conditions | grasp position error [mm] "
      "| grasp velocity error [mm/s] | max tracking error [mm] | rotor saturation [s] | success |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for run in sorted(out.iterdir()):
    example, margin, condition = run.name.rsplit("_", 2)
    sim = json.loads((run / "simulation.json").read_text())
    plan = json.loads((run / "plan.json").read_text())
    grasp = sim["grasps"][0]
    what = "nominal" if condition == "nominal" else f"mass x{condition}, 20 ms lag, noise"
    print(f"| ({example[-1]}) | {margin[1:]} | {plan['total_time']:.3f} ({plan['maneuver']}) | {what} "
          f"| {1000 * grasp['max_position_error']:.2f} | {1000 * grasp['max_velocity_error']:.1f} "
          f"| {1000 * sim['max_tracking_error']:.1f} | {sim['saturation_time']:.3f} | {sim['success']} |")
PY
