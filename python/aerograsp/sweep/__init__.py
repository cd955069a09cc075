"""Sweeps: plan and simulate a grid or a random sample of scenario variants, in parallel.

``aerograsp sweep SPEC -o OUTDIR`` (docs/sweeps.md). The modules, in the order data flows:
:mod:`~aerograsp.sweep.spec` (the SPEC file), :mod:`~aerograsp.sweep.grid` (its points),
:mod:`~aerograsp.sweep.variant` (a point applied to the base scenario),
:mod:`~aerograsp.sweep.runner` (one point: plan, simulate, one row),
:mod:`~aerograsp.sweep.executors` (where points run: in process, a process pool, Dask),
:mod:`~aerograsp.sweep.store` (the durable journal and the results table),
:mod:`~aerograsp.sweep.summary` and :mod:`~aerograsp.sweep.plots` (what the sweep found),
:mod:`~aerograsp.sweep.cli` (the subcommand).
"""
from .grid import Point, sweep_points
from .runner import PointTask, run_point
from .spec import SweepSpec, load_spec, parse_spec
from .store import read_table, table_path

__all__ = ["Point", "PointTask", "SweepSpec", "load_spec", "parse_spec", "read_table", "run_point", "sweep_points",
           "table_path"]
