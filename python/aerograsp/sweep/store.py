"""A sweep's output directory: the durable journal of finished points and the results table.

``OUTDIR/points.jsonl`` gets one JSON line per finished point, appended, flushed and
fsync'ed before the next result is accepted, so an interrupted sweep (Ctrl-C, a killed
job, a power cut) loses at most the points that were still running. A torn last line
(the write that was interrupted) is dropped when the directory is opened again. The
journal is keyed by each point's key (:func:`aerograsp.sweep.grid.point_key`); a resumed
sweep skips every key it holds. Each invocation of the sweep is numbered (``run`` column),
so one can tell which rows a resumed run computed.

``OUTDIR/sweep.json`` holds the spec's fingerprint: resuming into a directory that holds
another base scenario's results is refused rather than mixed.

At the end of a run the rows of the spec's points are written, sorted by point index, to
``results.parquet`` (with pyarrow) or ``results.csv`` (without it).
"""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

from .._fields import fail
from .runner import RESULT_COLUMNS, Row

JOURNAL = "points.jsonl"
META = "sweep.json"
LOCK = ".sweep.lock"
#: The files a fresh (--no-resume) run removes: only ones the sweep itself writes.
OWN_FILES = (JOURNAL, META, "results.parquet", "results.csv", "summary.json")
FORMAT_VERSION = 1


def table_columns(parameter_names: Sequence[str]) -> List[Tuple[str, type]]:
    """The results table's columns, in order, with their types."""
    return ([("index", int), ("key", str)] + [(name, float) for name in parameter_names]
            + list(RESULT_COLUMNS) + [("run", int)])


def _read_journal(path: Path) -> List[Row]:
    """The journal's rows; a torn last line is cut off the file (appends continue after it)."""
    if not path.exists():
        return []
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):  # the write that was interrupted: drop it, or the next append would be glued to it
        with open(path, "r+b") as f:
            f.truncate(end)
            os.fsync(f.fileno())
    rows = []
    for number, line in enumerate(data[:end].splitlines(), start=1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            fail("--output", f"{path} line {number} is corrupt (not a torn last write): remove it or use --no-resume")
    return rows


def _fsync_directory(path: Path) -> None:
    # A new file's directory entry is durable only once the directory itself is synced.
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class SweepStore:
    """The output directory of one sweep; use as a context manager (it holds a lock)."""

    def __init__(self, outdir: "str | Path", fingerprint: str, resume: bool = True) -> None:
        self.outdir = Path(outdir)
        self.fingerprint = fingerprint
        self.resume = resume
        self.finished: Dict[str, Row] = {}
        self.run = 1
        self._journal: Optional[Any] = None
        self._lock: Optional[Any] = None

    def __enter__(self) -> "SweepStore":
        try:
            self.outdir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            fail("--output", f"cannot create {self.outdir}: {exc.strerror}")
        self._acquire_lock()
        try:
            self._open_journal()
        except BaseException:
            self.__exit__(None, None, None)  # `with` does not call __exit__ when __enter__ raises
            raise
        return self

    def _open_journal(self) -> None:
        if not self.resume:
            self._clear()
        self._check_meta()
        rows = _read_journal(self.outdir / JOURNAL)
        self.finished = {row["key"]: row for row in rows}
        self.run = max((int(row.get("run", 0)) for row in rows), default=0) + 1
        self._journal = open(self.outdir / JOURNAL, "a", encoding="utf-8")
        _fsync_directory(self.outdir)

    def __exit__(self, *exc_info: Any) -> None:
        if self._journal is not None:
            self._journal.close()
            self._journal = None
        if self._lock is not None:
            self._lock.close()  # closing the file releases the lock
            self._lock = None

    def _acquire_lock(self) -> None:
        """Two sweeps appending to one journal would interleave: refuse the second."""
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock, as documented
            return
        self._lock = open(self.outdir / LOCK, "w", encoding="utf-8")
        try:
            fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            self._lock = None
            fail("--output", f"{self.outdir} is in use by another running sweep")

    def _clear(self) -> None:
        for name in OWN_FILES:
            (self.outdir / name).unlink(missing_ok=True)
        for png in self.outdir.glob("sweep_*.png"):
            png.unlink()

    def _check_meta(self) -> None:
        path = self.outdir / META
        if path.exists():
            meta = json.loads(path.read_text(encoding="utf-8"))
            if meta.get("fingerprint") != self.fingerprint:
                fail("--resume", f"{self.outdir} holds a sweep of another base scenario or settings "
                                 f"(fingerprint {meta.get('fingerprint')}, this spec {self.fingerprint}); "
                                 "use --no-resume to start over, or another OUTDIR")
            return
        if (self.outdir / JOURNAL).exists():
            fail("--resume", f"{self.outdir} has {JOURNAL} but no {META}: use --no-resume to start over")
        path.write_text(json.dumps({"format": FORMAT_VERSION, "fingerprint": self.fingerprint}, indent=2) + "\n",
                        encoding="utf-8")

    def record(self, row: Row) -> Row:
        """Append one finished point durably; returns the row with its ``run`` number."""
        assert self._journal is not None, "SweepStore.record outside its context"
        row = dict(row, run=self.run)
        self._journal.write(json.dumps(row, allow_nan=False, separators=(",", ":")) + "\n")
        self._journal.flush()
        os.fsync(self._journal.fileno())
        self.finished[row["key"]] = row
        return row

    def write_table(self, rows: Iterable[Row], parameter_names: Sequence[str]) -> Path:
        """Write ``rows`` (one per finished point of the spec) as the results table; returns its path."""
        rows = sorted(rows, key=lambda r: r["index"])
        columns = table_columns(parameter_names)
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            return _write_csv(self.outdir / "results.csv", rows, columns)
        (self.outdir / "results.csv").unlink(missing_ok=True)  # one table only: no stale CSV beside the Parquet
        return _write_parquet(self.outdir / "results.parquet", rows, columns)


_ARROW_TYPES = {int: "int64", float: "float64", str: "string", bool: "bool_"}


def _write_parquet(path: Path, rows: List[Row], columns: List[Tuple[str, type]]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema([(name, getattr(pa, _ARROW_TYPES[kind])()) for name, kind in columns])
    table = pa.Table.from_pylist([{name: row.get(name) for name, _ in columns} for row in rows], schema=schema)
    tmp = path.with_suffix(".parquet.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)  # a reader never sees half a table
    return path


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest string that round-trips exactly
    return str(value)


def _write_csv(path: Path, rows: List[Row], columns: List[Tuple[str, type]]) -> Path:
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow([name for name, _ in columns])
        for row in rows:
            writer.writerow([_cell(row.get(name)) for name, _ in columns])
    os.replace(tmp, path)
    return path


def read_table(path: "str | Path") -> List[Row]:
    """The rows of a results table (Parquet or CSV; CSV cells typed back as the writer's columns)."""
    path = Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        return pq.read_table(path).to_pylist()
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        return [{name: _parse_cell(name, value) for name, value in row.items()} for row in reader]


_INT_COLUMNS = {"index", "evaluations", "run"}
_STR_COLUMNS = {"key", "status", "reason", "maneuver"}


def _parse_cell(name: str, value: str) -> Any:
    if value == "":
        return None
    if name in _INT_COLUMNS:
        return int(value)
    if name in _STR_COLUMNS:
        return value
    if value in ("true", "false"):
        return value == "true"
    return float(value)


def table_path(outdir: "str | Path") -> Path:
    """The results table of OUTDIR (Parquet when present, else CSV)."""
    outdir = Path(outdir)
    parquet = outdir / "results.parquet"
    return parquet if parquet.exists() else outdir / "results.csv"


__all__ = ["SweepStore", "table_columns", "read_table", "table_path", "JOURNAL", "META"]
