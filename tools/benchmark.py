#!/usr/bin/env python3
"""Benchmarks of issue 3, section 5 (run on demand, never part of the test suite).

Builds the C++ benchmarks (build-bench/, Release) and runs, pinned to one core:
  1. one Algorithm 2 solve (tools/bench/bench_transfer.cpp),
  2. one full three-case plan of paper example (a), plus the local-search comparison
     (tools/bench/bench_planner.cpp),
  3. the same plan through the CLI, process start included (`aerograsp plan ... -q`).
Prints the raw outputs and a Markdown table for docs/benchmarks.md.

    python3 tools/benchmark.py [--runs N]      (after tools/setup.sh)
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build-bench"


def pinned(cmd: list[str]) -> list[str]:
    return (["taskset", "-c", "0"] if shutil.which("taskset") else []) + cmd


def build() -> None:
    subprocess.run(["cmake", "-S", str(ROOT), "-B", str(BUILD), "-DCMAKE_BUILD_TYPE=Release",
                    "-DAEROGRASP_BUILD_BENCHMARKS=ON", "-DAEROGRASP_BUILD_TESTS=OFF"], check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", str(BUILD), "-j2", "--target", "bench_transfer", "bench_planner"], check=True,
                   stdout=subprocess.DEVNULL)


def run(cmd: list[str]) -> str:
    out = subprocess.run(pinned(cmd), check=True, capture_output=True, text=True).stdout
    print(out)
    return out


def cli_plan_times(runs: int) -> list[float]:
    exe = shutil.which("aerograsp") or sys.exit("aerograsp is not installed: run tools/setup.sh first")
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(runs):
            t0 = time.perf_counter()
            subprocess.run(pinned([exe, "plan", str(ROOT / "examples/paper_a.yaml"), "-o", tmp, "-q"]), check=True)
            times.append(time.perf_counter() - t0)
    return times


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=30, help="runs of the plan and CLI benchmarks (default 30)")
    args = parser.parse_args()
    build()
    run([str(BUILD / "tools/bench_transfer"), "3000"])
    run([str(BUILD / "tools/bench_planner"), str(args.runs), "40"])
    cli = sorted(cli_plan_times(args.runs))
    q = statistics.quantiles(cli, n=4)
    print(f"CLI plan of paper (a), process start included: median {statistics.median(cli) * 1e3:.0f} ms, "
          f"IQR [{q[0] * 1e3:.0f}, {q[2] * 1e3:.0f}] ms over {len(cli)} runs")
    print(f"\nmachine: {cpu_name()}, {os.cpu_count()} cores, one core used (taskset -c 0)")


if __name__ == "__main__":
    main()
