#!/usr/bin/env python3
"""Does the test suite catch the bugs that matter? A fixed list of one-line mutations of the core.

Each mutation replaces one exact piece of text in one source file (the text must occur exactly
once, so that a refactoring that moves it makes the script fail loudly instead of mutating
nothing), runs the tests that guard it, and restores the file. A mutation is *caught* when
those tests fail, *survived* when they pass.

* C++ mutations edit src/ in the repository, rebuild incrementally (``cmake --build BUILD``,
  one object file and the links) and run the whole of ``ctest`` (stopping at the first
  failure). BUILD must be a configured build with ``-DAEROGRASP_BUILD_TESTS=ON``.
* Python mutations edit the *installed* copy of the package (``import aerograsp``'s
  directory; the repository's source is never touched) and run the pytest files listed with
  them. The frame mutations run the export and flight tests only, not the frame unit tests:
  the point is that a wrong frame shows end to end (the test vehicle converts on its own).

Usage (from the repository root, with the package installed in the active environment):

    tools/mutation_check.py [--build-dir build] [--jobs 2] [--only NAME ...] [--list]

Prints one line per mutation (caught/survived, what failed first, seconds) and a summary with
the total duration; exits 1 if any mutation survived or could not be applied. Not part of
``tools/test.sh``: it rebuilds the library once per C++ mutation (see docs/testing.md for how
long it takes). The build directory is rebuilt from the restored sources at the end.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Tuple

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    """One exact text replacement in one file, and the tests that must catch it."""

    name: str
    area: str
    path: str          # relative to the repository (C++) or to the installed package (Python)
    old: str
    new: str
    python: bool = False
    pytest_files: Tuple[str, ...] = field(default_factory=tuple)


MUTATIONS: List[Mutation] = [
    Mutation("allocation-sign", "allocation (eq. 1)", "src/model/vehicle.cpp",
             "0.0, kfl, 0.0, -kfl,", "0.0, -kfl, 0.0, kfl,"),
    Mutation("flatness-yaw-rate", "flatness map (y_C')", "src/model/flatness.cpp",
             "const double dy0 = -r * c, dy1 = -r * sn;", "const double dy0 = r * c, dy1 = r * sn;"),
    Mutation("class1-gyroscopic-torque", "Class I maneuver (eq. 11)", "src/maneuvers/horizontal_maneuver.cpp",
             "inputs_.torque = w.cross(vehicle.inertia * w);", "inputs_.torque = -w.cross(vehicle.inertia * w);"),
    Mutation("class2-ode-sign", "Class II maneuver (eq. 13)", "src/maneuvers/vertical_maneuver.cpp",
             "- rho * sb * xid * xid) / (rho * cb)", "+ rho * sb * xid * xid) / (rho * cb)"),
    Mutation("class2-w-min-95", "Class II admissible duration (w_min)", "src/maneuvers/vertical_maneuver.cpp",
             "(in.rotor_speeds.minCoeff() - v.rotor_speed_min) / v.rotor_speed_max",
             "(in.rotor_speeds.minCoeff() - 0.95 * v.rotor_speed_min) / v.rotor_speed_max"),
    Mutation("feasibility-w-max-105", "feasibility bounds (Constraint 2)", "src/model/feasibility.cpp",
             "return std::max((highest - v.rotor_speed_max) / v.rotor_speed_max,",
             "return std::max((highest - 1.05 * v.rotor_speed_max) / v.rotor_speed_max,"),
    Mutation("feasibility-w-min-95", "feasibility bounds (Constraint 2)", "src/model/feasibility.cpp",
             "(v.rotor_speed_min - lowest) / v.rotor_speed_min);\n}",
             "(0.95 * v.rotor_speed_min - lowest) / v.rotor_speed_min);\n}"),
    Mutation("bspline-basis-off-by-one", "B-spline basis (A2.3)", "src/transfer/bspline.cpp",
             "left(j) = t - U(s + 1 - j);", "left(j) = t - U(s - j);"),
    Mutation("break-piece-choice", "transfer evaluate() at a shared break", "src/transfer/transfer.cpp",
             "const double probe = tc + kBreakRoundOff * duration();",
             "const double probe = tc + 0.0 * kBreakRoundOff * duration();"),
    Mutation("grasp-window-end", "grasp inside the target window", "src/planning/candidate_evaluation.cpp",
             "std::min(tg.window_end - q.grasp_duration - p_.start_time,",
             "std::min(tg.window_end - p_.start_time,"),
    Mutation("frames-no-xy-swap", "W to NED frames", "mavlink/transport/frames.py",
             "W_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])",
             "W_TO_NED = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])",
             python=True, pytest_files=("tests/python/mavlink/test_mavlink_export.py", "tests/python/mavlink/test_mavlink_fly.py")),
    Mutation("frames-no-xy-swap-in-flight", "W to NED frames, seen in flight", "mavlink/transport/frames.py",
             "W_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])",
             "W_TO_NED = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])",
             python=True, pytest_files=(
                 "tests/python/mavlink/test_mavlink_fly.py::test_the_vehicle_flies_the_plan_in_the_world_frame",)),
    Mutation("frames-yaw-offset", "W to NED yaw", "mavlink/transport/frames.py",
             "return wrap_pi(math.pi / 2.0 - np.asarray(psi, dtype=float))",
             "return wrap_pi(np.asarray(psi, dtype=float))",
             python=True, pytest_files=("tests/python/mavlink/test_mavlink_export.py", "tests/python/mavlink/test_mavlink_fly.py")),
    Mutation("setpoint-type-mask", "setpoint type_mask", "mavlink/transport/frames.py",
             "        return mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE\n",
             "        return mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE\n",
             python=True, pytest_files=("tests/python/mavlink/test_mavlink_export.py", "tests/python/mavlink/test_mavlink_fly.py")),
]


def package_dir() -> Path:
    out = subprocess.run([sys.executable, "-c", "import aerograsp, os; print(os.path.dirname(aerograsp.__file__))"],
                         capture_output=True, text=True, check=True)
    return Path(out.stdout.strip())


def target_file(m: Mutation, pkg: Optional[Path]) -> Path:
    return (pkg / m.path) if m.python else (ROOT / m.path)


def first_failure(output: str) -> str:
    """The first failing test named in ctest's or pytest's output (for the report)."""
    for pattern in (r"\d+ - (.+?) \(Failed\)", r"^FAILED (\S+)", r"\*\*\*Failed.*", r"^E\s+(.+)$"):
        match = re.search(pattern, output, re.MULTILINE)
        if match:
            return (match.group(1) if match.groups() else match.group(0)).strip()[:100]
    return output.strip().splitlines()[-1][:100] if output.strip() else "?"


def build(build_dir: Path, jobs: int) -> subprocess.CompletedProcess:
    return subprocess.run(["cmake", "--build", str(build_dir), "-j", str(jobs)], capture_output=True, text=True)


def run_tests(m: Mutation, build_dir: Path, jobs: int) -> Tuple[bool, str]:
    """(tests passed, their output)."""
    if m.python:
        cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *m.pytest_files]
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    else:
        done = subprocess.run(["ctest", "-j", str(jobs), "--stop-on-failure", "--output-on-failure"],
                              cwd=build_dir, capture_output=True, text=True)
    return done.returncode == 0, done.stdout + done.stderr


def check(m: Mutation, build_dir: Path, jobs: int, pkg: Optional[Path]) -> Tuple[str, str]:
    """('caught' | 'survived' | 'error', detail). The file is always restored."""
    path = target_file(m, pkg)
    original = path.read_text()
    count = original.count(m.old)
    if count != 1:
        return "error", f"the text to mutate occurs {count} times in {path}"
    try:
        path.write_text(original.replace(m.old, m.new))
        if not m.python:
            built = build(build_dir, jobs)
            if built.returncode != 0:  # the list must hold mutations that compile (-Werror too)
                return "error", "does not compile: " + first_failure(built.stdout)
        passed, output = run_tests(m, build_dir, jobs)
        return ("survived", "all tests passed") if passed else ("caught", first_failure(output))
    finally:
        path.write_text(original)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build-dir", default="build", help="configured CMake build with the tests (default build)")
    parser.add_argument("--jobs", type=int, default=2, help="parallel build and ctest jobs (default 2)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutations")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    args = parser.parse_args()

    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    if args.list or not chosen:
        for m in MUTATIONS:
            print(f"{m.name:28s} {m.area:40s} {m.path}")
        return 0 if args.list else 2
    build_dir = (ROOT / args.build_dir).resolve()
    if not (build_dir / "CMakeCache.txt").exists():
        print(f"error: --build-dir: {build_dir} is not a configured CMake build", file=sys.stderr)
        return 2
    pkg = package_dir() if any(m.python for m in chosen) else None
    if any(not m.python for m in chosen):
        base = build(build_dir, args.jobs)  # the unmutated build must be current and green
        if base.returncode != 0:
            print("error: the unmutated build fails:\n" + base.stdout[-2000:], file=sys.stderr)
            return 2

    started = time.monotonic()
    results = []
    try:
        for m in chosen:
            t0 = time.monotonic()
            verdict, detail = check(m, build_dir, args.jobs, pkg)
            seconds = time.monotonic() - t0
            results.append(verdict)
            print(f"{verdict:9s} {m.name:28s} {m.area:40s} {seconds:6.1f} s  {detail}", flush=True)
    finally:
        if any(not m.python for m in chosen):
            build(build_dir, args.jobs)  # back to the restored sources
    total = time.monotonic() - started
    caught, survived, errors = (results.count(v) for v in ("caught", "survived", "error"))
    print(f"mutation check: {caught} caught, {survived} survived, {errors} not applied, of {len(chosen)}; "
          f"{total:.0f} s ({os.cpu_count()} cores)")
    return 0 if survived == 0 and errors == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
