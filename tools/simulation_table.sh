#!/usr/bin/env bash
# Re-measures the table of closed-loop grasp errors (docs/simulation.md and docs/robustness.md):
# both paper examples, planned with rotor-speed margin 0 (minimum time) and 0.1, flown
# nominally, with 20 ms motor lag alone, with a 5 % heavier or lighter vehicle, 20 ms lag and
# the default sensor noise (seed 7), the same with linear rotor drag (0.3, 0.3, 0) 1/s, with
# and without the controller's drag and motor-lag feed-forward, and the mismatch with the
# per-rotor clamp allocation of before (issue 14) for comparison.
# Prints one markdown row per run. Needs the installed package (tools/setup.sh).
#
#   tools/simulation_table.sh [OUTDIR]     (default: out/simulation_table)
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-out/simulation_table}"
mkdir -p "${out}"
noise=(--noise --seed 7)
drag=(--drag 0.3 0.3 0)

run() {  # run NAME CONDITION EXAMPLE MARGIN [FLAGS...]
    local name="$1" condition="$2" example="$3" margin="$4"
    shift 4
    mkdir -p "${out}/${name}"
    printf '%s\n' "${condition}" > "${out}/${name}/condition.txt"
    aerograsp simulate "examples/${example}.yaml" -o "${out}/${name}" -q --no-figures \
        --rotor-speed-margin "${margin}" "$@"
}

for example in paper_a paper_b; do
    for margin in 0 0.1; do
        base="${example}_m${margin}"
        run "${base}_01" "nominal" "${example}" "${margin}"
        run "${base}_02" "20 ms lag" "${example}" "${margin}" --motor-lag 0.02
        run "${base}_03" "20 ms lag, lag feed-forward" "${example}" "${margin}" --motor-lag 0.02 --feed-forward
        i=4
        for scale in 1.05 0.95; do
            mismatch=(--mass-scale "${scale}" --motor-lag 0.02 "${noise[@]}")
            run "${base}_0${i}" "mass x${scale}, 20 ms lag, noise, clamp allocation" "${example}" "${margin}" \
                "${mismatch[@]}" --allocation clamp
            run "${base}_1${i}" "mass x${scale}, 20 ms lag, noise" "${example}" "${margin}" "${mismatch[@]}"
            run "${base}_2${i}" "mass x${scale}, 20 ms lag, noise, lag feed-forward" "${example}" "${margin}" \
                "${mismatch[@]}" --ff-motor-lag 0.02
            run "${base}_3${i}" "mass x${scale}, 20 ms lag, noise, drag" "${example}" "${margin}" \
                "${mismatch[@]}" "${drag[@]}"
            run "${base}_4${i}" "mass x${scale}, 20 ms lag, noise, drag, drag + lag feed-forward" "${example}" \
                "${margin}" "${mismatch[@]}" "${drag[@]}" --feed-forward
            i=$((i + 1))
        done
    done
done

python3 - "${out}" <<'PY'
import json, sys
from pathlib import Path

out = Path(sys.argv[1])
print("| example | rotor margin | plan total time [s] | conditions | grasp position error [mm] "
      "| grasp velocity error [mm/s] | max tracking error [mm] | rotor saturation [s] | grasped |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for run in sorted(p for p in out.iterdir() if (p / "simulation.json").is_file()):
    example, margin, _ = run.name.rsplit("_", 2)
    sim = json.loads((run / "simulation.json").read_text())
    plan = json.loads((run / "plan.json").read_text())
    grasp = sim["grasps"][0]
    what = (run / "condition.txt").read_text().strip()
    print(f"| ({example[-1]}) | {margin[1:]} | {plan['total_time']:.3f} ({plan['maneuver']}) | {what} "
          f"| {1000 * grasp['max_position_error']:.2f} | {1000 * grasp['max_velocity_error']:.1f} "
          f"| {1000 * sim['max_tracking_error']:.1f} | {sim['saturation_time']:.3f} | {sim['success']} |")
PY
