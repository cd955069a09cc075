#!/usr/bin/env python3
"""A Markdown table of `aerograsp fly` results: one row per OUTDIR/flight.json.

    python3 tools/sitl/flight_table.py OUTDIR [OUTDIR ...]

Columns: status, the plan's duration, the vehicle's tracking error (max over the plan, max in
the closure window), the gripper-to-target error over the closure window from the estimate
(LOCAL_POSITION_NED + ATTITUDE) and from the simulator's truth (max / RMS), and the start
correction's offset. Then the same maxima over all rows.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import List, Optional


def _get(doc: dict, *keys: str) -> Optional[float]:
    for key in keys:
        if not isinstance(doc, dict) or doc.get(key) is None:
            return None
        doc = doc[key]
    return doc


def _fmt(value: Optional[float], digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def main(argv: List[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    print("| flight | status | plan s | tracking max m | closure tracking max m | gripper (estimate) max / RMS m "
          "| gripper (truth) max / RMS m | start offset m |")
    print("|---|---|---|---|---|---|---|---|")
    worst = {"est": 0.0, "truth": 0.0}
    for outdir in argv:
        doc = json.loads((Path(outdir) / "flight.json").read_text())
        offset = _get(doc, "start_correction", "position_offset_m")
        norm = None if offset is None else sum(x * x for x in offset) ** 0.5
        est, tru = _get(doc, "gripper_to_target_m", "estimate"), _get(doc, "gripper_to_target_m", "truth")
        for key, err in (("est", est), ("truth", tru)):
            if err and err.get("max") is not None:
                worst[key] = max(worst[key], err["max"])
        print(f"| {Path(outdir).name} | {doc['status']} | {doc['plan_end'] - doc['plan_start']:.2f} "
              f"| {_fmt(_get(doc, 'tracking_error_m', 'max'))} | {_fmt(_get(doc, 'grasp_tracking_error_m', 'max'))} "
              f"| {_fmt(_get(est or {}, 'max'))} / {_fmt(_get(est or {}, 'rms'))} "
              f"| {_fmt(_get(tru or {}, 'max'))} / {_fmt(_get(tru or {}, 'rms'))} | {_fmt(norm)} |")
    print(f"\nworst gripper-to-target over the closure: estimate {worst['est']:.3f} m, truth {worst['truth']:.3f} m")
    return 0


def _parse(argv: List[str]) -> List[str]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("outdirs", nargs="+", metavar="OUTDIR", help="an `aerograsp fly -o` directory")
    outdirs = parser.parse_args(argv).outdirs
    missing = [d for d in outdirs if not (Path(d) / "flight.json").is_file()]
    if missing:
        parser.exit(2, f"error: no flight.json in {missing[0]}\n")
    return outdirs


if __name__ == "__main__":
    sys.exit(main(_parse(sys.argv[1:])))
