"""`aerograsp export` (CSV and tlog round trips, resampling) and the feasibility gate."""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli, io
from aerograsp.mavlink.setpoints import gate
from aerograsp.mavlink.transport.frames import LocalOrigin
from aerograsp.mavlink.setpoints.tlog import read_tlog
from aerograsp.io.plan_files import load_plan_dir

ROOT = Path(__file__).resolve().parents[3]
LOG_START = 1_700_000_000.0


def plan_example(outdir: Path, sample_rate: "float | None" = None) -> Path:
    args = ["plan", str(ROOT / "examples" / "paper_a.yaml"), "-o", str(outdir), "-q"]
    if sample_rate is not None:
        args += ["--sample-rate", str(sample_rate)]
    assert cli.main(args) == 0
    return outdir


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    return plan_example(tmp_path_factory.mktemp("plan") / "paper_a")


def wrap_pi(angle):
    """Angles wrapped into (-pi, pi], as the wire's heading is."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def expected_ned(plan_dir: Path, origin: LocalOrigin = LocalOrigin()):
    """The plan's own rows (first of repeated times dropped) converted by hand, written out
    here rather than with the library's frame functions (a wrong frame there must show):
    north = y_w + N0, east = x_w + E0, down = -z_w + D0; vectors without the offset;
    yaw_ned = pi/2 - psi; yaw_rate_ned = -yaw_rate."""
    c = io.read_trajectory_csv(plan_dir / "trajectory.csv")
    keep = np.append(np.diff(c["t"]) > 1e-12, True)
    col = {k: v[keep] for k, v in c.items()}
    ned = lambda x, y, z: np.column_stack([col[y], col[x], -col[z]])  # noqa: E731
    offset = np.array([origin.north, origin.east, origin.down])
    return (col["t"], ned("x", "y", "z") + offset, ned("vx", "vy", "vz"), ned("ax", "ay", "az"),
            wrap_pi(np.pi / 2.0 - col["yaw"]), -col["yaw_rate"])


def test_expected_ned_by_hand_on_one_row():
    """The hand conversion above on numbers worked out on paper: W (1, 2, 3), yaw 0 (facing
    east) is NED (2 + 1, 1 + 2, -3 - 0.5) with the offset (1, 2, -0.5), heading pi/2."""
    col = {"x": np.array([1.0]), "y": np.array([2.0]), "z": np.array([3.0])}
    assert np.array_equal(np.column_stack([col["y"], col["x"], -col["z"]]) + [1.0, 2.0, -0.5], [[3.0, 3.0, -3.5]])
    assert wrap_pi(np.pi / 2.0 - 0.0) == pytest.approx(np.pi / 2.0)
    assert wrap_pi(np.pi / 2.0 - np.pi) == pytest.approx(-np.pi / 2.0)  # facing west: heading 270 deg


def test_csv_export_is_the_plan_in_ned(plan_dir, tmp_path):
    out = tmp_path / "sp.csv"
    assert cli.main(["export", str(plan_dir), "--format", "csv", "-o", str(out), "-q",
                     "--origin-offset", "1,2,-0.5"]) == 0
    with open(out, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "x", "y", "z", "vx", "vy", "vz", "afx", "afy", "afz", "yaw", "yaw_rate"]
    got = np.array(rows[1:], dtype=float)
    t, p, v, a, yaw, rate = expected_ned(plan_dir, LocalOrigin(1.0, 2.0, -0.5))
    assert np.array_equal(got[:, 0], t)
    assert np.max(np.abs(got[:, 1:4] - p)) < 1e-12
    assert np.max(np.abs(got[:, 4:7] - v)) < 1e-12
    assert np.max(np.abs(got[:, 7:10] - a)) < 1e-12
    assert np.max(np.abs(wrap_pi(got[:, 10] - yaw))) < 1e-12
    assert np.max(np.abs(got[:, 11] - rate)) < 1e-12


def test_tlog_round_trip_within_float32(plan_dir, tmp_path):
    out = tmp_path / "sp.tlog"
    assert cli.main(["export", str(plan_dir), "--format", "tlog", "-o", str(out), "-q",
                     "--log-start", str(LOG_START), "--target-system", "3"]) == 0
    log = read_tlog(out)  # pymavlink's own tlog reader (mavutil.mavlink_connection)
    t, p, v, a, yaw, _ = expected_ned(plan_dir)
    assert len(log) == len(t)
    stamps = np.array([ts for ts, _ in log])
    # pymavlink keeps the timestamp's two low bits as a link id: allow 3 us besides rounding
    assert np.max(np.abs(stamps - (LOG_START + t - t[0]))) < 5e-6
    msgs = [m for _, m in log]
    assert [m.time_boot_ms for m in msgs] == [int(round((ti - t[0]) * 1000)) for ti in t]
    assert {(m.target_system, m.target_component, m.coordinate_frame, m.type_mask) for m in msgs} == \
        {(3, 1, 1, 2048)}
    got = np.array([[m.x, m.y, m.z, m.vx, m.vy, m.vz, m.afx, m.afy, m.afz, m.yaw] for m in msgs])
    want = np.column_stack([p, v, a, yaw])
    assert np.array_equal(got, want.astype(np.float32).astype(float))  # exactly float32 rounding
    assert np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-30)) <= 2 ** -24


def test_resampled_export_between_rows(plan_dir, tmp_path):
    """Drop every other row of the plan (keeping phase boundaries), resample it at the
    original rate, and compare with the rows that were dropped: the Hermite interpolation
    error at twice the plan's spacing, an upper bound for the plan's own."""
    rows = list(csv.reader(open(plan_dir / "trajectory.csv", newline="")))
    header, body = rows[0], rows[1:]
    phase = [r[1] for r in body]
    keep = [i for i in range(len(body)) if i % 2 == 0 or i == len(body) - 1
            or (i > 0 and phase[i] != phase[i - 1]) or (i + 1 < len(body) and phase[i] != phase[i + 1])]
    sparse = tmp_path / "sparse"
    sparse.mkdir()
    shutil.copy(plan_dir / "plan.json", sparse / "plan.json")
    with open(sparse / "trajectory.csv", "w", newline="") as fh:
        csv.writer(fh).writerows([header] + [body[i] for i in keep])
    rate = round(1.0 / float(np.median(np.diff([float(r[0]) for r in body]))))
    out = tmp_path / "sp.csv"
    assert cli.main(["export", str(sparse), "--format", "csv", "-o", str(out), "-q", "--rate", str(rate)]) == 0
    got = np.loadtxt(out, delimiter=",", skiprows=1)
    t, p, v, a, yaw, _ = expected_ned(plan_dir)
    i = np.clip(np.searchsorted(t, got[:, 0] - 1e-9), 0, len(t) - 1)
    on_row = np.abs(t[i] - got[:, 0]) < 1e-9  # grid times that are rows of the full plan
    assert on_row.sum() > 0.9 * len(got)
    g, i = got[on_row], i[on_row]
    assert np.max(np.abs(g[:, 1:4] - p[i])) < 1e-8
    assert np.max(np.abs(g[:, 4:7] - v[i])) < 1e-5
    assert np.max(np.abs(g[:, 7:10] - a[i])) < 1e-2
    assert np.max(np.abs(wrap_pi(g[:, 10] - yaw[i]))) < 1e-5


def copy_plan(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def edit_csv(path: Path, row: int, column: str, value) -> None:
    lines = list(csv.reader(open(path, newline="")))
    lines[row + 1][lines[0].index(column)] = value
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows(lines)


def test_gate_accepts_the_example(plan_dir):
    assert gate.problems(load_plan_dir(plan_dir)) == []


def test_gate_nan_is_bad_input(plan_dir, tmp_path, capsys):
    bad = copy_plan(plan_dir, tmp_path / "nan")
    edit_csv(bad / "trajectory.csv", 40, "vy", "nan")
    code = cli.main(["export", str(bad), "--format", "csv", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("error: trajectory.csv.vy: non-finite") and "\n" not in err
    assert not (tmp_path / "x.csv").exists()


def test_gate_unknown_phase_is_bad_input(plan_dir, tmp_path, capsys):
    bad = copy_plan(plan_dir, tmp_path / "phase")
    edit_csv(bad / "trajectory.csv", 40, "phase", "nan")
    code = cli.main(["export", str(bad), "--format", "csv", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("error: trajectory.csv.phase: unknown phase 'nan'") and "\n" not in err


@pytest.mark.parametrize("cut", ["head", "tail"])
def test_gate_truncated_csv_is_refused(plan_dir, tmp_path, capsys, cut):
    # A CSV cut short (a copy interrupted, an edit) would end the flight early or start it off
    # the plan: its rows must span plan.json's t_start .. t_end.
    bad = copy_plan(plan_dir, tmp_path / cut)
    lines = (bad / "trajectory.csv").read_text().splitlines(keepends=True)
    kept = [lines[0]] + (lines[2:] if cut == "head" else lines[1:len(lines) // 2])
    (bad / "trajectory.csv").write_text("".join(kept))
    code = cli.main(["export", str(bad), "--format", "csv", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 3 and err.startswith("infeasible: plan refused: trajectory.csv ") and "t_" in err, err
    assert not (tmp_path / "x.csv").exists()


def test_gate_rotor_violation_is_refused(plan_dir, tmp_path, capsys):
    bad = copy_plan(plan_dir, tmp_path / "rotor")
    doc = json.loads((bad / "plan.json").read_text())
    doc["vehicle"]["rotor_speed_max"] = 0.97 * doc["rotor_speed_range"][1]  # the plan now exceeds it by ~3 %
    (bad / "plan.json").write_text(json.dumps(doc))
    code = cli.main(["export", str(bad), "--format", "csv", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 3 and err.startswith("infeasible: plan refused:") and "rad/s" in err


def test_gate_inconsistent_csv_is_refused(plan_dir, tmp_path):
    for column, delta in (("x", 1e-3), ("w2", 5.0), ("yaw", 1e-3)):
        bad = copy_plan(plan_dir, tmp_path / column)
        c = io.read_trajectory_csv(bad / "trajectory.csv")
        edit_csv(bad / "trajectory.csv", 300, column, repr(float(c[column][300]) + delta))
        problems = gate.problems(load_plan_dir(bad))
        assert len(problems) == 1 and "inconsistent" in problems[0], (column, problems)


def test_gate_small_rotor_excess_within_tolerance_passes(plan_dir, tmp_path):
    ok = copy_plan(plan_dir, tmp_path / "tol")
    doc = json.loads((ok / "plan.json").read_text())
    doc["vehicle"]["rotor_speed_max"] = doc["rotor_speed_range"][1] / 1.004  # 0.4 % over: tolerated
    (ok / "plan.json").write_text(json.dumps(doc))
    assert gate.problems(load_plan_dir(ok)) == []


def test_export_bad_options_are_one_line_errors(plan_dir, tmp_path, capsys):
    cases = [(["--rate", "-5"], "--rate"), (["--rate", "1e9"], "--rate"), (["--origin-offset", "1,2"], "--origin-offset"),
             (["--target-system", "300"], "--target-system")]
    for extra, field in cases:
        code = cli.main(["export", str(plan_dir), "--format", "tlog", "-o", str(tmp_path / "x.tlog"), *extra])
        err = capsys.readouterr().err.strip()
        assert code == 2 and err.startswith(f"error: {field}:") and "\n" not in err, err
    code = cli.main(["export", str(tmp_path / "missing"), "--format", "csv", "-o", str(tmp_path / "x.csv")])
    assert code == 2 and capsys.readouterr().err.startswith("error: PLAN_DIR:")
