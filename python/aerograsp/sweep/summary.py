"""``OUTDIR/summary.json``: what a sweep found, in a few numbers.

``success_rate`` is the share of finished points whose plan is feasible and, when the sweep
simulates, whose grasp held in closed loop; ``feasible_rate`` the share with a feasible
plan. ``best`` is the successful point of least total time (ties: the lower index). Every
value is finite JSON: a statistic of no points is null.
"""
from __future__ import annotations

import json
import statistics
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from .runner import STATUSES, Row
from .spec import SweepSpec


def _rate(count: int, total: int) -> Optional[float]:
    return count / total if total else None


def _best(rows: Sequence[Row], names: Sequence[str]) -> Optional[Dict[str, Any]]:
    winners = [r for r in rows if r["success"] and r["total_time"] is not None]
    if not winners:
        return None
    best = min(winners, key=lambda r: (r["total_time"], r["index"]))
    return {"index": best["index"], "key": best["key"], "parameters": {n: best[n] for n in names},
            "total_time": best["total_time"], "maneuver": best["maneuver"]}


def _total_time_stats(rows: Sequence[Row]) -> Optional[Dict[str, float]]:
    times = [r["total_time"] for r in rows if r["status"] == "ok" and r["total_time"] is not None]
    if not times:
        return None
    return {"min": min(times), "median": statistics.median(times), "max": max(times)}


def summarize(spec: SweepSpec, rows: Sequence[Row], total_points: int, run: Dict[str, Any]) -> Dict[str, Any]:
    """The summary document of the finished ``rows`` of a sweep of ``total_points`` points;
    ``run`` describes this invocation (executor, computed, reused, elapsed_s, results, plots)."""
    names = spec.parameter_names
    finished = len(rows)
    successes = sum(1 for r in rows if r["success"])
    feasible = sum(1 for r in rows if r["status"] == "ok")
    return {
        "name": spec.name,
        "mode": spec.mode,
        "base": spec.base_source,
        "parameters": names,
        "simulate": spec.simulate,
        "points": total_points,
        "finished": finished,
        "complete": finished == total_points,
        "counts": {status: sum(1 for r in rows if r["status"] == status) for status in STATUSES},
        "successes": successes,
        "success_rate": _rate(successes, finished),
        "feasible_rate": _rate(feasible, finished),
        "total_time": _total_time_stats(rows),
        "best": _best(rows, names),
        "run": run,
    }


def write_summary(path: "str | Path", summary: Dict[str, Any]) -> None:
    """Write summary.json (strict JSON: no NaN or infinity)."""
    Path(path).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")


def summary_line(summary: Dict[str, Any]) -> str:
    """One line for the terminal."""
    c = summary["counts"]
    rate = summary["success_rate"]
    best = summary["best"]
    head = "sweep complete" if summary["complete"] else "sweep incomplete"
    text = (f"{head}: {summary['finished']}/{summary['points']} points ({c['ok']} ok, {c['infeasible']} infeasible, "
            f"{c['invalid']} invalid, {c['error']} error), success rate "
            f"{'-' if rate is None else f'{100 * rate:.1f} %'}")
    if best is not None:
        text += f", best {best['total_time']:.3f} s at point {best['index']}"
    return text


__all__: List[str] = ["summarize", "write_summary", "summary_line"]
