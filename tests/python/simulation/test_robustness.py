"""Issue 14 through `aerograsp simulate`: the minimum-time plans do not diverge under motor
lag and mass error (judged from simulation.csv alone: the true position against the
commanded one), the 10 %-margin plans grasp with rotor drag, lag and mass error when the
controller's feed-forward knows the drag and the lag (re-judged from the pose columns), and
the new options refuse bad values by name."""
from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Dict

import numpy as np
import pytest
import yaml

from aerograsp import cli

from independent_checker import gripper_offset, quaternion_to_matrix

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"


def simulate(scenario: Path, outdir: Path, *extra: str) -> int:
    return cli.main(["simulate", str(scenario), "-o", str(outdir), "-q", "--no-figures", *extra])


def read_csv(path: Path) -> Dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([row[j] for row in body]) if name == "phase" else
            np.array([float(row[j]) for row in body]) for j, name in enumerate(header)}


def stack(columns: Dict[str, np.ndarray], names: str) -> np.ndarray:
    return np.column_stack([columns[n] for n in names.split()])


@pytest.mark.parametrize("example, scale, seed", [("paper_a", 1.05, 3), ("paper_b", 0.95, 5)])
def test_minimum_time_plans_do_not_diverge_under_motor_lag(example, scale, seed, tmp_path):
    """Margin 0 (the defaults' minimum-time plan), 20 ms lag, 5 % mass error, noise: before
    issue 14, (b) flew 1.8 m and 13 m off its plan; the bound of the issue is 0.3 m."""
    assert simulate(EXAMPLES / f"{example}.yaml", tmp_path, "--motor-lag", "0.02", "--mass-scale", str(scale),
                    "--noise", "--seed", str(seed)) == 0
    sim = read_csv(tmp_path / "simulation.csv")
    error = np.linalg.norm(stack(sim, "x y z") - stack(sim, "x_cmd y_cmd z_cmd"), axis=1)
    assert error.max() <= 0.3
    summary = json.loads((tmp_path / "simulation.json").read_text())
    assert summary["plan"]["rotor_speed_margin"] == 0.0 and summary["options"]["allocation"] == "prioritized"
    # The rotors did hit their limits (the case is a real test of the allocation).
    assert summary["saturation_time"] > 0.1


@pytest.mark.parametrize("example, scale", [("paper_a", 1.05), ("paper_b", 0.95)])
def test_margin_plans_grasp_with_drag_lag_and_mass_error_given_the_feed_forward(example, scale, tmp_path):
    scenario = yaml.safe_load((EXAMPLES / f"{example}.yaml").read_text())
    assert simulate(EXAMPLES / f"{example}.yaml", tmp_path, "--rotor-speed-margin", "0.1", "--drag", "0.3", "0.3",
                    "0", "--motor-lag", "0.02", "--mass-scale", str(scale), "--noise", "--seed", "7",
                    "--feed-forward") == 0
    summary = json.loads((tmp_path / "simulation.json").read_text())
    options = summary["options"]
    assert options["drag"] == [0.3, 0.3, 0.0] and options["feed_forward"] == {
        "drag": [0.3, 0.3, 0.0], "motor_time_constant": 0.02}
    plan = json.loads((tmp_path / "plan.json").read_text())
    sim = read_csv(tmp_path / "simulation.csv")
    t = sim["t"]
    rows = (t >= plan["t_grasp"]) & (t <= plan["t_grasp"] + scenario["gripper"]["grasp_time_min"])
    R = quaternion_to_matrix(stack(sim, "qw qx qy qz")[rows])
    r_g = gripper_offset(scenario["gripper"])
    o_g = stack(sim, "x y z")[rows] + R @ r_g
    v_g = stack(sim, "vx vy vz")[rows] + np.einsum("nij,nj->ni", R, np.cross(stack(sim, "p q r")[rows], r_g))
    velocity = np.asarray(scenario["target"]["velocity"], float)
    o_t = np.asarray(scenario["target"]["position"], float) + np.outer(t[rows] - plan["t_grasp"], velocity)
    assert np.linalg.norm(o_g - o_t, axis=1).max() <= 0.02
    assert np.linalg.norm(v_g - velocity, axis=1).max() <= 0.10
    assert summary["success"] is True


def _paper_a_with(block: dict) -> dict:
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    simulation = scenario.setdefault("simulation", {})
    simulation.update(block)
    return scenario


@pytest.mark.parametrize("block, flags, field", [
    ({"drag": [0.3, -0.1, 0.0]}, [], "simulation.drag[1]"),
    ({"drag": 0.3}, [], "simulation.drag"),
    ({"allocation": "mix"}, [], "simulation.allocation"),
    ({"anti_windup": 1}, [], "simulation.anti_windup"),
    ({"feed_forward": {"drag": [0.1, 0.1]}}, [], "simulation.feed_forward.drag"),
    ({"feed_forward": {"motor_time_constant": -0.02}}, [], "simulation.feed_forward.motor_time_constant"),
    ({"feed_forward": {"lag": 0.02}}, [], "simulation.feed_forward.lag"),
    ({}, ["--drag", "0.3", "-0.3", "0"], "--drag"),
    ({}, ["--ff-motor-lag", "-1"], "--ff-motor-lag"),
])
def test_bad_robustness_options_exit_2_naming_the_option(block, flags, field, tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_paper_a_with(block)))
    assert simulate(path, tmp_path / "out", *flags) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {field}"), err


def test_scenario_block_reaches_the_core(tmp_path):
    """The same run from scenario keys as from flags: identical results."""
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_paper_a_with({
        "drag": [0.2, 0.25, 0.0], "motor_time_constant": 0.02, "allocation": "clamp", "anti_windup": False,
        "feed_forward": {"drag": [0.2, 0.25, 0.0], "motor_time_constant": 0.02}})))
    assert simulate(path, tmp_path / "keys", "--rotor-speed-margin", "0.1") == 0
    assert simulate(EXAMPLES / "paper_a.yaml", tmp_path / "flags", "--rotor-speed-margin", "0.1", "--drag", "0.2",
                    "0.25", "0", "--motor-lag", "0.02", "--allocation", "clamp", "--no-anti-windup",
                    "--feed-forward") == 0
    a = json.loads((tmp_path / "keys" / "simulation.json").read_text())
    b = json.loads((tmp_path / "flags" / "simulation.json").read_text())
    assert a["options"] == b["options"]
    assert a["max_tracking_error"] == b["max_tracking_error"]
    # And the options change the flight (the drag is simulated, not only recorded).
    assert simulate(EXAMPLES / "paper_a.yaml", tmp_path / "plain", "--rotor-speed-margin", "0.1") == 0
    c = json.loads((tmp_path / "plain" / "simulation.json").read_text())
    assert abs(c["max_tracking_error"] - a["max_tracking_error"]) > 1e-4
