"""`aerograsp sweep`: a small sweep through the process pool, Dask's LocalCluster and a Dask
scheduler address gives identical rows; an interrupted sweep resumes without recomputing
its finished points; every feasible plan passes the independent checker; bad specs exit 2
naming the key. Kept cheap (36 points, 20 global and 15 local evaluations per maneuver case,
10 Hz records)."""
from __future__ import annotations

import copy
import json
import logging
import math
import sys
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest
import yaml

from aerograsp import cli, io, planning
from aerograsp.scenario import parse_scenario
from aerograsp.sweep import grid, load_spec, read_table, table_path
from aerograsp.sweep.plots import write_plots
from aerograsp.sweep.runner import TIMING_COLUMNS, plan_point
from aerograsp.sweep.store import JOURNAL, SweepStore
from aerograsp.sweep.variant import apply_point

from independent_checker import check_plan

ROOT = Path(__file__).resolve().parents[3]

#: Paper example (a) with a fixed-timing target, so that a short window is infeasible.
BASE = yaml.safe_load((ROOT / "examples" / "paper_a.yaml").read_text())
BASE["target"].update({"timing": "fixed", "time": 0.0, "window": [0.0, 20.0]})

SPEC = {
    "name": "test-sweep",
    "base": BASE,
    "parameters": {
        "gripper.beta": {"min": 2.3, "max": 2.8, "count": 3},
        "vehicle.mass": {"values": [0.9, 1.1, 2.1]},     # 2.1 kg cannot hover: recorded as invalid
        "target.speed": {"values": [0.5, 1.5]},
        "target.window[1]": {"values": [1.5, 20.0]},     # a 1.5 s window: infeasible
    },
    "simulate": True,
    "planner": {"max_evaluations": 15, "global_max_evaluations": 20},
    "simulation": {"record_rate": 10},
}
POINTS = 3 * 3 * 2 * 2
NAMES = list(SPEC["parameters"])


def write_spec(directory: Path, spec: dict, name: str = "spec.yaml") -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / name
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def sweep(spec_path: Path, outdir: Path, *extra: str) -> int:
    return cli.main(["sweep", str(spec_path), "-o", str(outdir), "-q", *extra])


def summary(outdir: Path) -> dict:
    return json.loads((outdir / "summary.json").read_text())


def by_key(rows: List[dict]) -> Dict[str, dict]:
    """Rows keyed by point, without the columns that measure the machine or the invocation."""
    drop = set(TIMING_COLUMNS) | {"run"}
    return {r["key"]: {k: v for k, v in r.items() if k not in drop} for r in rows}


def assert_same_rows(a: List[dict], b: List[dict]) -> None:
    """Same points, same values: strings and flags equal, numbers within 1e-12, order ignored."""
    ka, kb = by_key(a), by_key(b)
    assert ka.keys() == kb.keys()
    for key, row in ka.items():
        other = kb[key]
        assert row.keys() == other.keys()
        for column, value in row.items():
            if isinstance(value, float) and not isinstance(value, bool):
                assert other[column] is not None and abs(value - other[column]) <= 1e-12, (key, column)
            else:
                assert value == other[column], (key, column)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """The uninterrupted sweep through the local process pool (2 workers)."""
    directory = tmp_path_factory.mktemp("sweep")
    spec_path = write_spec(directory, SPEC)
    outdir = directory / "pool"
    assert sweep(spec_path, outdir, "--workers", "2") == 0
    return {"spec": spec_path, "outdir": outdir, "rows": read_table(table_path(outdir))}


def test_pool_sweep_records_every_point(reference):
    rows, s = reference["rows"], summary(reference["outdir"])
    assert len(rows) == POINTS == s["points"] == s["finished"] and s["complete"]
    assert [r["index"] for r in rows] == list(range(POINTS))
    assert s["counts"] == {"ok": 12, "infeasible": 12, "invalid": 12, "error": 0}
    assert s["run"]["executor"] == "process pool (2 workers)" and s["run"]["computed"] == POINTS
    for r in rows:
        if r["status"] == "ok":
            assert r["simulated"] and r["success"] and r["grasp_position_error"] < 0.02
            assert math.isfinite(r["total_time"]) and r["maneuver"]
        else:
            assert not r["success"] and r["reason"] and r["total_time"] is None
    best = min((r for r in rows if r["success"]), key=lambda r: r["total_time"])
    assert s["best"]["key"] == best["key"] and s["success_rate"] == pytest.approx(12 / POINTS)
    for png in s["run"]["plots"]:
        assert (reference["outdir"] / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(s["run"]["plots"]) == 2


def test_dask_local_cluster_gives_identical_results(reference, tmp_path):
    outdir = tmp_path / "dask"
    assert sweep(reference["spec"], outdir, "--dask", "local", "--workers", "2") == 0
    assert summary(outdir)["run"]["executor"].startswith("dask LocalCluster")
    assert_same_rows(read_table(table_path(outdir)), reference["rows"])


def test_dask_scheduler_address_gives_identical_results(reference, tmp_path):
    import distributed  # a test dependency (extra `test`)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://",
                                  host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        outdir = tmp_path / "remote"
        assert sweep(reference["spec"], outdir, "--dask", cluster.scheduler_address, "--dask-timeout", "10") == 0
    assert summary(outdir)["run"]["executor"] == f"dask scheduler {cluster.scheduler_address}"
    assert_same_rows(read_table(table_path(outdir)), reference["rows"])


def test_unreachable_scheduler_exits_2(reference, tmp_path, capsys):
    assert sweep(reference["spec"], tmp_path / "x", "--dask", "tcp://127.0.0.1:9", "--dask-timeout", "1") == 2
    assert capsys.readouterr().err.startswith("error: --dask: cannot connect")


def test_interrupted_sweep_resumes_without_recomputing(reference, tmp_path):
    spec_path = write_spec(tmp_path, SPEC)
    outdir = tmp_path / "resumed"
    assert sweep(spec_path, outdir, "--workers", "1", "--max-points", "7") == 0
    first = summary(outdir)
    assert (first["finished"], first["complete"], first["run"]["computed"]) == (7, False, 7)
    first_keys = {r["key"] for r in read_table(table_path(outdir))}
    with open(outdir / JOURNAL, "a", encoding="utf-8") as f:  # a write torn by the interruption
        f.write('{"index": 7, "key": "0123')
    assert sweep(spec_path, outdir, "--workers", "2") == 0
    second = summary(outdir)
    assert second["complete"] and second["run"]["run"] == 2
    assert (second["run"]["reused"], second["run"]["computed"]) == (7, POINTS - 7)
    rows = read_table(table_path(outdir))
    assert {r["key"] for r in rows if r["run"] == 1} == first_keys  # not recomputed: still run 1's rows
    assert len((outdir / JOURNAL).read_text().splitlines()) == POINTS  # torn line gone, no duplicate
    assert_same_rows(rows, reference["rows"])
    assert sweep(spec_path, outdir, "--workers", "1") == 0 and summary(outdir)["run"]["computed"] == 0


def test_resume_refuses_another_base_and_no_resume_starts_over(tmp_path, capsys):
    spec_path = write_spec(tmp_path, SPEC)
    outdir = tmp_path / "out"
    assert sweep(spec_path, outdir, "--workers", "1", "--max-points", "2", "--no-plots") == 0
    other = copy.deepcopy(SPEC)
    other["planner"]["max_evaluations"] = 16
    other_path = write_spec(tmp_path, other, "other.yaml")
    assert sweep(other_path, outdir, "--max-points", "0") == 2
    assert capsys.readouterr().err.startswith("error: --resume: ")
    assert sweep(other_path, outdir, "--no-resume", "--max-points", "1", "--no-plots") == 0
    assert summary(outdir)["finished"] == 1


def test_every_feasible_plan_passes_the_independent_checker(reference, tmp_path):
    spec = load_spec(reference["spec"])
    checked = 0
    for row in reference["rows"]:
        if row["status"] != "ok":
            continue
        variant = apply_point(spec.base, {name: row[name] for name in NAMES})
        variant["planner"]["sample_rate"] = 1000  # the 1 kHz independent check
        scenario = parse_scenario(variant)
        result = plan_point(scenario)
        assert result.plan.total_time == pytest.approx(row["total_time"], abs=1e-12)  # the sweep's plan
        samples = planning.sample(result, scenario)
        outdir = tmp_path / row["key"]
        outdir.mkdir()
        io.write_trajectory_csv(outdir / "trajectory.csv", samples)
        io.write_plan_json(outdir / "plan.json", io.plan_summary(scenario, result, samples))
        report = check_plan(io.read_trajectory_csv(outdir / "trajectory.csv"),
                            json.loads((outdir / "plan.json").read_text()), variant)
        assert report.failures == [], (row["key"], report.failures)
        checked += 1
    assert checked == 12


def _mutated(path: str, value) -> dict:
    spec = copy.deepcopy(SPEC)
    node = spec
    keys = path.split("/")
    for key in keys[:-1]:
        node = node[key]
    node[keys[-1]] = value
    return spec


@pytest.mark.parametrize("path, value, field", [
    ("paramters", {}, "paramters"),
    ("parameters/gripper.alpah", {"values": [0.0]}, "parameters.gripper.alpah"),
    ("parameters/gripper.beta/cout", 3, "parameters.gripper.beta.cout"),
    ("parameters/gripper.rho", {"values": [0.3, -0.1]}, "parameters.gripper.rho.values[1]"),
    ("parameters/vehicle.mass", {"min": 1.0, "max": 1.2}, "parameters.vehicle.mass.count"),
    ("parameters/target.timing", {"values": [1.0]}, "parameters.target.timing"),
    ("planner/max_evals", 3, "planner.max_evals"),
    ("simulation/record_rte", 3, "simulation.record_rte"),
    ("base/gripper/bta", 2.0, "base.gripper.bta"),
    ("samples", 10, "samples"),
    ("mode", "latin", "mode"),
    ("planner/global_strategy", "annealing", "planner.global_strategy"),
])
def test_bad_spec_keys_exit_2_naming_the_key(tmp_path, capsys, path, value, field):
    spec_path = write_spec(tmp_path, _mutated(path, value))
    assert sweep(spec_path, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {field}: ") and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_the_first_formats_global_search_block_points_to_the_planner_block(tmp_path, capsys):
    spec = copy.deepcopy(SPEC)
    spec["global_search"] = {"max_evaluations": 20}
    assert sweep(write_spec(tmp_path, spec), tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert err.startswith("error: global_search: ") and "planner:" in err and "global_max_evaluations" in err, err


def test_random_mode_is_seeded_and_computes_each_point_once():
    spec = copy.deepcopy(SPEC)
    spec.update(mode="random", samples=40, seed=3)
    spec["parameters"] = {"gripper.beta": {"min": 2.3, "max": 2.8}, "vehicle.mass": {"values": [0.9, 1.1]}}
    a = grid.sweep_points(load_spec_from(spec))
    assert a == grid.sweep_points(load_spec_from(spec)) and len(a) == 40
    assert all(2.3 <= p.parameters["gripper.beta"] <= 2.8 for p in a)
    spec["parameters"]["gripper.beta"] = {"values": [2.4, 2.6]}
    assert len(grid.sweep_points(load_spec_from(spec))) == 4  # 40 draws, 4 distinct points


def load_spec_from(data: dict):
    from aerograsp.sweep import parse_spec

    return parse_spec(data, ROOT)


def test_grid_points_and_target_speed():
    spec = load_spec_from(SPEC)
    points = grid.sweep_points(spec)
    assert len(points) == POINTS and len({p.key for p in points}) == POINTS
    assert [p.parameters["gripper.beta"] for p in points[::12]] == [2.3, 2.55, 2.8]
    assert grid.point_key({"a": 1, "b": 2.5}) == grid.point_key({"b": 2.5, "a": 1.0})
    variant = apply_point(spec.base, {"target.speed": 2.0, "target.velocity[0]": 1.0})
    assert np.linalg.norm(variant["target"]["velocity"]) == pytest.approx(2.0)
    assert variant["target"]["velocity"][0] == pytest.approx(2.0 / math.sqrt(2.0))


def test_csv_table_without_pyarrow_round_trips(reference, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # `import pyarrow` now raises ImportError
    with SweepStore(tmp_path, "f" * 16) as store:
        path = store.write_table(reference["rows"], NAMES)
    assert path.name == "results.csv" and "nan" not in path.read_text().lower()
    assert read_table(path) == reference["rows"]


def test_one_swept_dimension_gives_line_plots(reference, tmp_path):
    rows = [r for r in reference["rows"] if r["vehicle.mass"] == 0.9 and r["target.speed"] == 0.5
            and r["target.window[1]"] == 20.0]
    paths = write_plots(tmp_path, rows, NAMES)
    assert [p.name for p in paths] == ["sweep_success_rate.png", "sweep_total_time.png"]
