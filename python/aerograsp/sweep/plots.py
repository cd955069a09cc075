"""Summary figures of a sweep (matplotlib, Agg backend): success rate and total time.

The dimensions are the swept parameters that take at least two values among the finished
points. A parameter with at most ``MAX_LEVELS`` distinct values (a grid axis) is shown
level by level; one with more (a random range) is cut into ``BINS`` equal-width bins.

- One dimension: ``sweep_success_rate.png`` (bars) and ``sweep_total_time.png`` (mean over
  the feasible points with their min-max range) against it.
- Two or more: one heat map per pair of dimensions in each figure, each cell the mean over
  every point in it (so over all values of the other parameters): the success rate, and
  the mean total time of the feasible points. A cell without such a point stays blank.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from .runner import Row

MAX_LEVELS = 12
BINS = 8
#: Cells are annotated with their value up to this many per heat map (beyond, text is unreadable).
MAX_ANNOTATED_CELLS = 64


@dataclass
class Dimension:
    """A swept parameter as plotted: its level labels and each row's level."""

    name: str
    labels: List[str]
    level: np.ndarray  # (rows,) int


@dataclass(frozen=True)
class Metric:
    """A plotted quantity: the file stem, a label, which rows count, and each row's value."""

    stem: str
    label: str
    value: Callable[[Row], Optional[float]]
    cmap: str
    limits: Optional[Tuple[float, float]]


METRICS = (
    Metric("sweep_success_rate", "success rate", lambda r: 1.0 if r["success"] else 0.0, "RdYlGn", (0.0, 1.0)),
    Metric("sweep_total_time", "mean total time of feasible plans [s]",
           lambda r: r["total_time"] if r["status"] == "ok" else None, "viridis", None),
)


def _dimension(name: str, values: np.ndarray) -> Optional[Dimension]:
    distinct = np.unique(values)
    if len(distinct) < 2:
        return None
    if len(distinct) <= MAX_LEVELS:
        return Dimension(name, [f"{v:.4g}" for v in distinct], np.searchsorted(distinct, values))
    edges = np.linspace(distinct[0], distinct[-1], BINS + 1)
    level = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, BINS - 1)
    return Dimension(name, [f"{0.5 * (a + b):.3g}" for a, b in zip(edges[:-1], edges[1:])], level)


def dimensions(rows: Sequence[Row], names: Sequence[str]) -> List[Dimension]:
    """The plotted dimensions, in the spec's order."""
    dims = (_dimension(n, np.array([float(r[n]) for r in rows])) for n in names)
    return [d for d in dims if d is not None]


def cell_means(rows: Sequence[Row], dims: Sequence[Dimension], metric: Metric) -> np.ndarray:
    """The metric's mean per cell of ``dims`` (first dimension first); NaN where no row counts.
    (NaN stays in memory: matplotlib leaves it blank; nothing here is written as a number.)"""
    shape = tuple(len(d.labels) for d in dims)
    sums, counts = np.zeros(shape), np.zeros(shape)
    for i, row in enumerate(rows):
        value = metric.value(row)
        if value is not None:
            cell = tuple(int(d.level[i]) for d in dims)
            sums[cell] += value
            counts[cell] += 1
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def _limits(panels: List[np.ndarray], metric: Metric) -> Tuple[float, float]:
    """Shared colour limits, so that every panel of a figure reads on one scale."""
    if metric.limits is not None:
        return metric.limits
    finite = np.concatenate([p[np.isfinite(p)] for p in panels]) if panels else np.array([])
    if finite.size == 0:
        return 0.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    return (lo, hi) if hi > lo else (lo - 0.5, hi + 0.5)


def _heatmap(ax, matrix: np.ndarray, x: Dimension, y: Dimension, metric: Metric, limits: Tuple[float, float]):
    image = ax.imshow(np.ma.masked_invalid(matrix), origin="lower", aspect="auto", cmap=metric.cmap,
                      vmin=limits[0], vmax=limits[1])
    ax.set_xticks(range(len(x.labels)), x.labels, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(y.labels)), y.labels, fontsize=8)
    ax.set_xlabel(x.name)
    ax.set_ylabel(y.name)
    if matrix.size <= MAX_ANNOTATED_CELLS:
        for (j, i), value in np.ndenumerate(matrix):
            if np.isfinite(value):
                ax.text(i, j, f"{value:.2f}", ha="center", va="center", fontsize=8,
                        color=label_color(image.cmap(image.norm(value))))
    return image


def label_color(rgba: Sequence[float]) -> str:
    """Black on a light cell, white on a dark one (relative luminance of the cell's colour,
    ITU-R BT.709 weights on linearized sRGB), so that every label stays readable."""
    def linear(c: float) -> float:
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    r, g, b = (linear(float(c)) for c in rgba[:3])
    return "black" if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.179 else "white"


def _pairs_figure(plt, rows: Sequence[Row], dims: List[Dimension], metric: Metric):
    pairs = list(itertools.combinations(dims, 2))
    # cell_means' first axis is the image's rows (y), so pass (y, x).
    panels = [cell_means(rows, [y, x], metric) for x, y in pairs]
    limits = _limits(panels, metric)
    ncols = min(3, len(pairs))
    nrows = math.ceil(len(pairs) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 4.2 * nrows), squeeze=False, constrained_layout=True)
    image = None
    for ax, (x, y), matrix in zip(axes.flat, pairs, panels):
        image = _heatmap(ax, matrix, x, y, metric, limits)
    for ax in list(axes.flat)[len(pairs):]:
        ax.set_visible(False)
    fig.colorbar(image, ax=axes.ravel().tolist(), label=metric.label, shrink=0.8)
    fig.suptitle(f"{metric.label} (each cell: mean over the other parameters)", fontsize=10)
    return fig


def _line_figure(plt, rows: Sequence[Row], dim: Dimension, metric: Metric):
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    levels = np.arange(len(dim.labels))
    means = cell_means(rows, [dim], metric)
    if metric.limits is not None:  # a rate: bars from zero
        ax.bar(levels, np.nan_to_num(means), color="tab:green")
        ax.set_ylim(*metric.limits)
    else:
        per_level = [[metric.value(r) for i, r in enumerate(rows) if dim.level[i] == k] for k in levels]
        values = [[v for v in vs if v is not None] for vs in per_level]
        lo = np.array([min(v) if v else np.nan for v in values])
        hi = np.array([max(v) if v else np.nan for v in values])
        ax.fill_between(levels, lo, hi, color="tab:blue", alpha=0.2, label="min - max")
        ax.plot(levels, means, "o-", color="tab:blue", label="mean")
        ax.legend(fontsize=8)
    ax.set_xticks(levels, dim.labels, rotation=45, ha="right")
    ax.set_xlabel(dim.name)
    ax.set_ylabel(metric.label)
    ax.grid(True, alpha=0.3)
    return fig


def write_plots(outdir: "str | Path", rows: Sequence[Row], names: Sequence[str]) -> List[Path]:
    """Write the summary figures of ``rows`` into ``outdir``; returns their paths (none when
    no parameter takes two values among the rows)."""
    import matplotlib

    matplotlib.use("Agg")  # files only: no display needed (and none on a server)
    import matplotlib.pyplot as plt

    dims = dimensions(rows, names)
    if not dims:
        return []
    paths = []
    for metric in METRICS:
        fig = _line_figure(plt, rows, dims[0], metric) if len(dims) == 1 else _pairs_figure(plt, rows, dims, metric)
        path = Path(outdir) / f"{metric.stem}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


__all__ = ["write_plots", "dimensions", "cell_means", "label_color", "Dimension", "METRICS", "MAX_LEVELS", "BINS"]
