"""``aerograsp sweep SPEC -o OUTDIR``: plan (and fly) every point of a sweep, in parallel.

Exit codes: 0 the sweep ran (infeasible or failed points are results, counted in
summary.json), 2 bad input (one line ``error: <field>: ...``), 130 interrupted (the
finished points are kept: run the same command again to resume), 1 a bug.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

from .._fields import fail
from ..cli.help_format import ParagraphHelpFormatter
from .executors import DEFAULT_TIMEOUT, make_executor
from .grid import Point, sweep_points
from .runner import PointTask, Row
from .spec import SweepSpec, load_spec
from .store import SweepStore
from .summary import summarize, summary_line, write_summary


class _SweepBar:
    """A tqdm bar over the points (stderr), counting the ones already finished; a no-op when
    disabled or when tqdm is not installed (an optional dependency must not stop a sweep)."""

    def __init__(self, enabled: bool, total: int, initial: int) -> None:
        self._bar: Any = None
        self._failed = 0
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                return
            self._bar = tqdm(total=total, initial=initial, desc="sweep", unit="point", file=sys.stderr, leave=False)

    def __enter__(self) -> "_SweepBar":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        if self._bar is not None:
            self._bar.close()

    def update(self, row: Row) -> None:
        """One more point finished."""
        if self._bar is None:
            return
        self._failed += 0 if row["success"] else 1
        self._bar.update(1)
        self._bar.set_postfix_str(f"{self._failed} not successful", refresh=False)


def _workers(args: argparse.Namespace) -> int:
    if args.workers is not None and args.dask not in (None, "local"):
        fail("--workers", "not used with a scheduler address (the cluster has its own workers)")
    if args.workers is None:
        return os.cpu_count() or 1
    if args.workers < 1:
        fail("--workers", f"must be >= 1, got {args.workers}")
    return args.workers


def _check_options(args: argparse.Namespace) -> None:
    if args.max_points is not None and args.max_points < 0:
        fail("--max-points", f"must be >= 0, got {args.max_points}")
    if not args.dask_timeout > 0:
        fail("--dask-timeout", f"must be > 0, got {args.dask_timeout}")
    if not args.no_plots:
        try:  # an optional dependency: say so before the sweep rather than fail after it
            import matplotlib  # noqa: F401
        except ImportError:
            fail("plots", "matplotlib is not installed (pip install matplotlib, or pass --no-plots)")


def _finished_rows(points: List[Point], store: SweepStore) -> List[Row]:
    # Indices come from this spec: a refined grid renumbers the points it reuses.
    return [dict(store.finished[p.key], index=p.index) for p in points if p.key in store.finished]


def _finish(spec: SweepSpec, points: List[Point], store: SweepStore, run: Dict[str, Any], plots: bool) -> Dict[str, Any]:
    """Write the results table, the figures (when asked) and summary.json; returns the summary."""
    rows = _finished_rows(points, store)
    run["results"] = store.write_table(rows, spec.parameter_names).name
    run["plots"] = []
    if plots and rows:
        from .plots import write_plots

        run["plots"] = [p.name for p in write_plots(store.outdir, rows, spec.parameter_names)]
    summary = summarize(spec, rows, len(points), run)
    write_summary(store.outdir / "summary.json", summary)
    return summary


def _tasks(spec: SweepSpec, points: List[Point], store: SweepStore, limit: Optional[int]) -> List[PointTask]:
    todo = [p for p in points if p.key not in store.finished]
    if limit is not None:
        todo = todo[:limit]
    return [PointTask(p.index, p.key, p.parameters, spec.base, spec.simulate) for p in todo]


def run(args: argparse.Namespace) -> int:
    """The ``sweep`` subcommand; returns the exit code."""
    _check_options(args)
    workers = _workers(args)
    spec = load_spec(args.spec)
    points = sweep_points(spec)
    show = (not args.quiet and sys.stderr.isatty()) or args.progress
    started = time.perf_counter()
    with SweepStore(args.output, spec.fingerprint(), resume=args.resume) as store:
        tasks = _tasks(spec, points, store, args.max_points)
        executor = make_executor(workers, args.dask, args.dask_timeout)
        run_info: Dict[str, Any] = {"run": store.run, "executor": executor.description, "computed": 0,
                                    "reused": sum(1 for p in points if p.key in store.finished)}
        completed = False
        with executor:  # a scheduler that cannot be reached fails here, before anything is written
            try:
                with _SweepBar(show, len(points), run_info["reused"]) as bar:
                    for row in executor.map_unordered(tasks):
                        bar.update(store.record(row))
                        run_info["computed"] += 1
                completed = True
            finally:  # after an interrupt too: the table and summary.json show what is finished
                run_info["elapsed_s"] = time.perf_counter() - started
                summary = _finish(spec, points, store, run_info, plots=completed and not args.no_plots)
    if not args.quiet:
        print(f"{summary_line(summary)} -> {Path(args.output)}")
    return 0


DESCRIPTION = """\
Plan, and unless the spec says `simulate: false` fly in closed loop, every point of a grid
or of a seeded random sample over scenario and design parameters (dotted scenario keys such
as gripper.beta or vehicle.mass, and target.speed), in parallel: local processes by default,
Dask with --dask (an embedded LocalCluster, or a running scheduler's address). Every finished
point is appended durably to OUTDIR/points.jsonl: the same command run again resumes,
skipping them. OUTDIR receives results.parquet (results.csv without pyarrow), summary.json
and the figures sweep_success_rate.png and sweep_total_time.png. See docs/sweeps.md."""

EPILOG = """\
exit codes: 0 the sweep ran (infeasible points are results); 2 bad input (one line
"error: <field>: ..."); 130 interrupted (finished points are kept; re-run to resume);
1 internal error."""


def register(subparsers: "argparse._SubParsersAction") -> None:
    """Add the ``sweep`` subcommand to the ``aerograsp`` parser."""
    p = subparsers.add_parser("sweep", help="plan and simulate a grid or random sample of scenario variants in parallel",
                              description=DESCRIPTION, epilog=EPILOG,
                              formatter_class=ParagraphHelpFormatter)
    p.add_argument("spec", help="sweep spec file (.yaml, .yml or .json)")
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output directory (created if missing)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes, or Dask LocalCluster threads with --dask local "
                        "(default: the number of CPUs; 1 runs in this process)")
    p.add_argument("--dask", metavar="local|ADDRESS",
                   help="run on Dask: 'local' for an embedded LocalCluster, or a scheduler address "
                        "(tcp://host:8786) whose workers have aerograsp installed")
    p.add_argument("--dask-timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                   help=f"seconds to connect to the scheduler, wait for a worker, and shut down (default {DEFAULT_TIMEOUT:g})")
    p.add_argument("--resume", action=argparse.BooleanOptionalAction, default=True,
                   help="skip the points OUTDIR already holds (default); --no-resume starts over")
    p.add_argument("--max-points", type=int, metavar="K",
                   help="compute at most K new points in this run, then stop (run again to go on)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no summary line")
    p.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")
    p.set_defaults(handler=run)


__all__ = ["register", "run"]
