"""What a newcomer meets first: messages, help texts, figures and the files of a mission.

- a scenario (or sweep spec) with another extension than .yaml/.yml/.json is refused by name,
  saying which files are expected (not a YAML parse error of a Markdown file);
- an infeasible request names each distinct reason once ("(every case)" when they all
  share it) and, when every case fails in a
  transfer, the target's speed and the time full horizontal thrust needs to reach it
  (checked against that time computed here from the vehicle's parameters);
- every subcommand's --help fits in 80 columns;
- a mission's trajectory.csv yaw is continuous across task boundaries (no 2 pi jump), and
  still the yaw of the row's own attitude quaternion modulo 2 pi;
- the sweep heat map's labels contrast with their cells; ``plan --figure`` writes a PNG.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from aerograsp import cli

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"


def _run(capsys, *argv: str):
    code = cli.main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_a_scenario_with_another_extension_is_refused_by_name(tmp_path, capsys):
    notes = tmp_path / "notes.md"
    notes.write_text("# not a scenario\n")
    code, _, err = _run(capsys, "plan", str(notes), "-o", str(tmp_path / "out"))
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: scenario: ")
    assert "notes.md" in lines[0] and "'.md'" in lines[0]
    assert ".yaml" in lines[0] and ".yml" in lines[0] and ".json" in lines[0]
    assert "not valid" not in lines[0]  # the file is not parsed at all


def test_a_sweep_spec_with_another_extension_is_refused_by_name(tmp_path, capsys):
    spec = tmp_path / "spec.txt"
    spec.write_text("base: paper_a.yaml\n")
    code, _, err = _run(capsys, "sweep", str(spec), "-o", str(tmp_path / "out"), "-q")
    assert code == 2
    assert err.startswith("error: spec: ") and "'.txt'" in err and ".yaml" in err


def test_a_yaml_scenario_that_does_not_parse_says_yaml(tmp_path, capsys):
    bad = tmp_path / "bad.yml"
    bad.write_text("start: [unclosed\n")
    code, _, err = _run(capsys, "plan", str(bad), "-o", str(tmp_path / "out"))
    assert code == 2 and "is not valid YAML" in err


def test_an_impossible_target_speed_is_named_once_with_the_time_to_reach_it(tmp_path, capsys):
    data = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    data["target"]["velocity"] = [0, 1000, 0]
    data["planner"].update({"max_evaluations": 5, "global_strategy": "none", "polish_extra_control_points": 0})
    scenario = tmp_path / "fast.yaml"
    scenario.write_text(yaml.safe_dump(data))
    code, _, err = _run(capsys, "plan", str(scenario), "-o", str(tmp_path / "out"))
    assert code == 3
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("infeasible: ")
    message = lines[0]
    assert message.count("transfer in:") == 1, message  # one clause for the three cases
    assert "(every case)" in message
    assert "1000.0 m/s" in message and "target.velocity" in message
    # Independently: full thrust 4 k_f w_max^2 / m, minus gravity's share, horizontally.
    k_f, w_max, mass, g = 6.0e-6, 900.0, 1.0, 9.81
    horizontal = math.sqrt((4 * k_f * w_max**2 / mass) ** 2 - g**2)
    assert f"{horizontal:.1f} m/s^2" in message
    assert f"{1000.0 / horizontal:.1f} s" in message


@pytest.mark.parametrize("command", ["plan", "simulate", "export", "fly", "sitl", "sweep"])
def test_every_help_text_fits_in_80_columns(command, capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    code, out, _ = _run(capsys, command, "--help")
    assert code == 0
    too_long = [line for line in out.splitlines() if len(line) > 80]
    assert not too_long, too_long
    assert "CONVENTIONS" not in out and "README" not in out  # a user has docs/, not those


def test_a_missions_yaw_is_continuous_across_task_boundaries(tmp_path, capsys):
    code, _, _ = _run(capsys, "plan", str(EXAMPLES / "mission_two_pick_place.yaml"), "-o", str(tmp_path), "-q")
    assert code == 0
    with open(tmp_path / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t"]) for r in rows])
    yaw = np.array([float(r["yaw"]) for r in rows])
    rate = np.array([float(r["yaw_rate"]) for r in rows])
    # Between rows the yaw moves by at most what its own rate allows (with room for its change).
    dt = np.diff(t)
    allowed = np.maximum(np.abs(rate[:-1]), np.abs(rate[1:])) * dt * 1.5 + 1e-6
    assert np.all(np.abs(np.diff(yaw)) <= allowed), float(np.max(np.abs(np.diff(yaw)) - allowed))
    # The attitude is unchanged: yaw equals the quaternion's Z-Y-X yaw modulo 2 pi.
    q = np.array([[float(r[k]) for k in ("qw", "qx", "qy", "qz")] for r in rows])
    w, x, y, z = q.T
    from_q = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    difference = np.angle(np.exp(1j * (yaw - from_q)))
    assert np.max(np.abs(difference)) < 1e-9


def test_heat_map_labels_contrast_with_their_cells():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import colormaps

    from aerograsp.sweep.plots import label_color

    viridis = colormaps["viridis"]
    assert label_color(viridis(0.0)) == "white"   # darkest cell (the 4.42 s of the example)
    assert label_color(viridis(1.0)) == "black"   # lightest
    assert label_color((1.0, 1.0, 1.0, 1.0)) == "black" and label_color((0.0, 0.0, 0.0, 1.0)) == "white"


def test_plan_figure_is_written(tmp_path, capsys):
    code, out, _ = _run(capsys, "plan", str(EXAMPLES / "paper_a.yaml"), "-o", str(tmp_path), "--figure")
    assert code == 0 and "vertical" in out
    png = tmp_path / "fig_plan.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
