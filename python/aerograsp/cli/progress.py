"""Progress bars (tqdm, on stderr) for the commands that plan missions and simulate them.

A bar that is not enabled does nothing, so callers never branch on ``--quiet``; nor does
one when tqdm is not installed (it is an optional dependency: a missing bar must not stop
a run).
"""
from __future__ import annotations

import sys

from .. import _core


def _tqdm(**kwargs):
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(file=sys.stderr, leave=False, **kwargs)


class MissionPlanningBar:
    """One bar over the objective evaluations of every maneuver case of every task."""

    def __init__(self, enabled: bool, tasks: int, cases: int, per_case: int) -> None:
        self._bar = None
        self._per_task = cases * per_case
        self._done = 0
        if enabled:
            self._bar = _tqdm(total=tasks * self._per_task, desc="planning", unit="eval")

    def __call__(self, task: int, p: _core.PlannerProgress) -> None:
        """A :data:`aerograsp.mission.TaskProgress` callback."""
        if self._bar is None:
            return
        # Cases stop early when they converge: count where the case stands, not every call.
        done = task * self._per_task + p.case_index * p.max_evaluations + min(p.evaluations, p.max_evaluations)
        self._bar.update(max(done - self._done, 0))
        self._done = max(done, self._done)
        best = "-" if p.best_total_time == float("inf") else f"{p.best_total_time:.3f} s"
        self._bar.set_postfix_str(f"task {task} {_core.to_string(p.kind)} best {best}", refresh=False)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self._bar is not None:
            self._bar.close()


class StageBar:
    """A bar over the named stages of a command (plan task 0, ..., simulate, figures)."""

    def __init__(self, enabled: bool, stages: int, desc: str) -> None:
        self._bar = None
        if enabled:
            self._bar = _tqdm(total=stages, desc=desc, unit="step")

    def start(self, stage: str) -> None:
        """Show which stage is running."""
        if self._bar is not None:
            self._bar.set_postfix_str(stage)

    def advance(self, steps: int = 1) -> None:
        """Mark ``steps`` stages as done."""
        if self._bar is not None:
            self._bar.update(steps)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self._bar is not None:
            self._bar.close()

    def write(self, message: str) -> None:
        """Print a line above the bar (or plainly, without one) on stdout."""
        if self._bar is not None:
            self._bar.write(message, file=sys.stdout)
        else:
            print(message)
