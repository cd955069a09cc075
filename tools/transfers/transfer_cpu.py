#!/usr/bin/env python3
"""CPU time per certified transfer, and whether a change of the planner changed the transfers
(a benchmark tool, issue 12).

For the transfers of the shipped paper examples' default plans and seeded random pairs (the
pairs of tools/transfers/transfer_reference.py, so the same optional `bench` extra), it plans
each transfer in the given configurations (transfer_reference.py's --extra names: ``b2`` the
default polish), prints its certified duration to 1e-9 s and the median CPU time of the calling
thread over --runs solves. ``--save FILE`` writes the durations; ``--compare FILE`` prints each
duration's relative difference to the saved one, the largest difference, and how many got
longer than --longer (default 0.1 %): the check that a faster evaluation computes the same
transfers.

Commands::

    python3 tools/transfers/transfer_cpu.py --random 20 --save before.json    # on the old build
    python3 tools/transfers/transfer_cpu.py --random 20 --compare before.json # on the new one
    python3 tools/transfers/transfer_cpu.py --random 100 --seed 7 --no-examples --runs 1
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Optional, Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))
import transfer_reference as tr  # noqa: E402  (the pairs and the configuration names)


def solve_cpu_ms(pair: tr.Pair, extra: str, runs: int):
    """The certified transfer of `pair` in configuration `extra` and its median CPU time (ms)."""
    times, result = [], None
    for _ in range(runs):
        began = time.thread_time()
        result, _ = tr.planner_transfer(pair.start, pair.goal, pair.vehicle, extra)
        times.append(1e3 * (time.thread_time() - began))
    return result, statistics.median(times)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--random", type=int, default=20, help="seeded random pairs (default 20)")
    parser.add_argument("--seed", type=int, default=12, help="their seed (default 12, the reference set's)")
    parser.add_argument("--no-examples", action="store_true", help="random pairs only")
    parser.add_argument("--extra", default="b2", help="configurations, as transfer_reference.py's (default b2)")
    parser.add_argument("--runs", type=int, default=5, help="solves per transfer for the CPU median (default 5)")
    parser.add_argument("--save", default=None, help="write the durations to this JSON file")
    parser.add_argument("--compare", default=None, help="compare the durations with this JSON file")
    parser.add_argument("--longer", type=float, default=1e-3, help="relative lengthening reported (default 1e-3)")
    args = parser.parse_args(argv)
    if args.runs < 1:
        print(f"error: --runs must be >= 1, got {args.runs}", file=sys.stderr)
        return 2

    if args.compare and not Path(args.compare).is_file():
        print(f"error: --compare: no such file: {args.compare}", file=sys.stderr)
        return 2
    pairs = ([] if args.no_examples else tr.example_pairs()) + tr.random_pairs(args.random, args.seed)
    extras = args.extra.split(",")
    saved = json.loads(Path(args.compare).read_text()) if args.compare else {}
    durations: dict = {}
    cpu = {e: [] for e in extras}
    differences = {e: [] for e in extras}
    print(f"{'pair':<14}" + "".join(f" {e + ' s':>13} {'ms':>7}" + (f" {'rel. diff':>10}" if saved else "")
                                    for e in extras))
    for pair in pairs:
        line = f"{pair.name:<14}"
        for e in extras:
            result, ms = solve_cpu_ms(pair, e, args.runs)
            key = f"{pair.name}/{e}"
            durations[key] = result.duration if result.feasible else None
            cpu[e].append(ms)
            line += f" {result.duration:13.9f} {ms:7.2f}"
            if saved:
                before = saved.get(key)
                if before is None or not result.feasible:
                    line += f" {'n/a':>10}"
                else:
                    diff = result.duration / before - 1.0
                    differences[e].append((diff, pair.name))
                    line += f" {diff:10.2e}"
        print(line, flush=True)
    print()
    for e in extras:
        c = sorted(cpu[e])

        def quartile(q: float) -> float:
            return c[int(q * (len(c) - 1))]
        print(f"{e}: CPU per transfer over {len(c)} pairs: median {quartile(0.5):.2f} ms, quartiles "
              f"{quartile(0.25):.2f}-{quartile(0.75):.2f} ms, range {c[0]:.2f}-{c[-1]:.2f} ms, mean "
              f"{statistics.mean(c):.2f} ms")
        if differences[e]:
            d = differences[e]
            largest = max(d, key=lambda x: abs(x[0]))
            longer = [x for x in d if x[0] > args.longer]
            print(f"{e}: against {args.compare}: largest relative difference {largest[0]:+.2e} ({largest[1]}), "
                  f"{sum(1 for x in d if x[0] > 0)} longer, {sum(1 for x in d if x[0] < 0)} shorter, "
                  f"{len(longer)} longer by more than {args.longer:.1e}"
                  + (": " + ", ".join(f"{n} {x:+.2e}" for x, n in longer) if longer else ""))
    if args.save:
        Path(args.save).write_text(json.dumps(durations, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
