#!/usr/bin/env python3
"""Where the planner's transfers lose time against the optimal-control reference (issue 12).

A benchmark tool (needs the optional `bench` extra, as tools/transfers/transfer_reference.py). For each
pair it solves the reference (tools/transfers/transfer_reference.py's multiple shooting, the best
verified of its two starts) and the planner's transfer in several configurations, and prints
for each how the rotor range is used over time:

- ``upper`` / ``lower``: fraction of the transfer's time with at least one rotor within 2 % of
  the rotor-speed range of w_max / w_min (an active bound of Constraint 2);
- ``interior``: fraction with no rotor that close to either bound (time the bounds do not
  decide: where a minimum-time solution is not bang-bang);
- ``full``: fraction with all four rotors near w_max (full thrust), ``idle`` all near w_min;
- ``tilt``: the largest angle between z_B and e3 (deg).

Commands::

    python3 tools/transfers/transfer_gap.py profile                       # paper (a)/(b) transfers, random/0
    python3 tools/transfers/transfer_gap.py profile --configs g8,g8e1000,g16 --random 3
    python3 tools/transfers/transfer_gap.py vertical                      # the closed-form case

Configurations: as tools/transfers/transfer_reference.py's --extra (``s2`` Subplex with 2 extra points,
``g8`` the gradient search with 8, ``2`` the default search), optionally followed by ``e<N>``: max_shape_evaluations N.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import transfer_reference as tr  # noqa: E402  (the reference and its pairs)

import aerograsp as ag  # noqa: E402

BAND = 0.02  # of the rotor-speed range: "at a bound"
SAMPLES = 2000  # samples of a planner transfer


def usage(speeds: np.ndarray, tilts: np.ndarray, weights: Optional[np.ndarray], model: tr.Model) -> Dict[str, float]:
    """How the rotor range is used: speeds K x 4 (rad/s) at K instants (or intervals) of
    weights (time fractions, equal when None), tilts (rad)."""
    band = BAND * (model.w_max - model.w_min)
    w = np.full(len(speeds), 1.0 / len(speeds)) if weights is None else weights / np.sum(weights)
    up = speeds >= model.w_max - band
    low = speeds <= model.w_min + band
    return {"upper": float(w @ up.any(axis=1)), "lower": float(w @ low.any(axis=1)),
            "interior": float(w @ ~(up.any(axis=1) | low.any(axis=1))), "full": float(w @ up.all(axis=1)),
            "idle": float(w @ low.all(axis=1)), "tilt_deg": math.degrees(float(np.max(tilts)))}


def reference_usage(ref: tr.Reference, model: tr.Model) -> Dict[str, float]:
    q = ref.states[:, 6:10]
    n = np.sum(q * q, axis=1)
    tilts = np.arccos(np.clip(1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2) / n, -1.0, 1.0))
    return usage(ref.inputs, tilts, None, model)


def transfer_usage(trajectory, vehicle: ag.VehicleParams, model: tr.Model) -> Dict[str, float]:
    T = trajectory.duration
    speeds, tilts = [], []
    for t in np.linspace(0.0, T, SAMPLES):
        flat = trajectory.evaluate(float(t))
        speeds.append(ag.flat_to_rotor_speeds(flat, vehicle))
        tilts.append(math.acos(max(-1.0, min(1.0, float(np.array(ag.flat_to_full_state(flat, vehicle).attitude)[2, 2])))))
    return usage(np.array(speeds), np.array(tilts), None, model)


def planner(start, goal, vehicle, config: str):
    """plan_transfer in a configuration "g8", "2", "g8e1000", "b2", "g4k" (see the module docstring)."""
    options = ag.PlannerOptions().transfer
    text = config
    if "e" in text:
        text, evaluations = text.split("e")
        options.max_shape_evaluations = int(evaluations)
    searches = {"g": ag.TransferShapeSearch.gradient, "s": ag.TransferShapeSearch.subplex,
                "b": ag.TransferShapeSearch.both}
    if text[:1] in searches:
        options.shape_search = searches[text[0]]
        text = text[1:]
    if text.endswith("k"):  # free knot placement
        options.free_knots = True
        text = text[:-1]
    options.extra_position_control_points = int(text)
    began = time.process_time()
    result = ag.plan_transfer(start, goal, vehicle, options)
    return result, time.process_time() - began


def boundary_thrust(flat: ag.FlatState, vehicle: ag.VehicleParams) -> float:
    """u1 = m |a + g e3| (N): the thrust a flat transfer has at a boundary state."""
    return vehicle.mass * float(np.linalg.norm(np.array(flat.acceleration) + [0.0, 0.0, vehicle.gravity]))


def best_reference(pair: tr.Pair, intervals: int, end_thrust: bool = False) -> Optional[tr.Reference]:
    model = tr.Model.of(pair.vehicle)
    thrusts = (boundary_thrust(pair.start, pair.vehicle), boundary_thrust(pair.goal, pair.vehicle)) if end_thrust \
        else None
    guide, _ = tr.planner_transfer(pair.start, pair.goal, pair.vehicle, ag.PlannerOptions().polish_extra_control_points)
    guesses = [(None, None)] + ([tr.guess_from_transfer(guide.trajectory, pair.vehicle, intervals)]
                                if guide.feasible else [])
    best = None
    for states, inputs in guesses:
        ref = tr.solve_reference(model, tr.rigid_state(pair.start, pair.vehicle), tr.rigid_state(pair.goal, pair.vehicle),
                                 guide.duration if guide.feasible else 2.0, states, inputs, intervals,
                                 end_thrusts=thrusts)
        if ref.verified and (best is None or ref.duration < best.duration):
            best = ref
    return best


def row(name: str, T: float, ref_T: float, u: Dict[str, float], cpu_ms: float = float("nan")) -> str:
    return (f"  {name:<10} {T:8.4f} {T / ref_T:6.3f} {u['upper']:6.2f} {u['lower']:6.2f} {u['interior']:8.2f} "
            f"{u['full']:5.2f} {u['idle']:5.2f} {u['tilt_deg']:6.1f} {cpu_ms:8.1f}")


HEADER = (f"  {'config':<10} {'T s':>8} {'ratio':>6} {'upper':>6} {'lower':>6} {'interior':>8} {'full':>5} "
          f"{'idle':>5} {'tilt':>6} {'cpu ms':>8}")


def run_profile(args) -> int:
    pairs = ([] if args.no_examples else tr.example_pairs()) + tr.random_pairs(args.random, args.seed)
    configs = args.configs.split(",")
    for pair in pairs:
        model = tr.Model.of(pair.vehicle)
        ref = best_reference(pair, args.intervals)
        print(pair.name)
        print(HEADER)
        if ref is None:
            print("  reference not verified")
            continue
        print(row("reference", ref.duration, ref.duration, reference_usage(ref, model), 1e3 * ref.solve_time_s))
        held = best_reference(pair, args.intervals, end_thrust=True)
        if held is not None:  # the boundary thrusts of the flat states held on the end intervals
            print(row("ref+thrust", held.duration, ref.duration, reference_usage(held, model), 1e3 * held.solve_time_s))
        for config in configs:
            result, cpu = planner(pair.start, pair.goal, pair.vehicle, config)
            if not result.feasible:
                print(f"  {config:<10} infeasible: {result.reason}")
                continue
            print(row(config, result.duration, ref.duration, transfer_usage(result.trajectory, pair.vehicle, model),
                      1e3 * cpu), flush=True)
    return 0


def run_vertical(args) -> int:
    vehicle = ag.default_vehicle()
    model = tr.Model.of(vehicle)
    configs = args.configs.split(",")
    print(f"vertical rest-to-rest moves, default vehicle; ratio = planner / closed form")
    for height in (1.0, 3.0):
        exact = tr.closed_form_vertical(model, height)
        print(f"height {height} m: closed form {exact:.5f} s")
        print(HEADER)
        for config in configs:
            result, cpu = planner(tr._flat((0, 0, 0)), tr._flat((0, 0, height)), vehicle, config)
            print(row(config, result.duration, exact, transfer_usage(result.trajectory, vehicle, model), 1e3 * cpu),
                  flush=True)
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    profile = sub.add_parser("profile", help="rotor-range usage of the reference and the planner, per pair")
    profile.add_argument("--configs", default="0,s2,g4,g8,g8e1000,g16")
    profile.add_argument("--random", type=int, default=1)
    profile.add_argument("--seed", type=int, default=12)
    profile.add_argument("--intervals", type=int, default=80)
    profile.add_argument("--no-examples", action="store_true")
    vertical = sub.add_parser("vertical", help="the vertical rest-to-rest case against its closed form")
    vertical.add_argument("--configs", default="0,s2,g2,g4,g8,g16")
    args = parser.parse_args(argv)
    return run_profile(args) if args.command == "profile" else run_vertical(args)


if __name__ == "__main__":
    sys.exit(main())
