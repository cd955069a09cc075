"""`aerograsp simulate` end to end: the paper example and the mission example flown in
closed loop, their grasps re-judged from simulation.csv alone (the pose columns and the
targets' known motion, not the simulator's own verdict), plan reuse with --plan, figures,
exit codes and the errors that name the bad option."""
from __future__ import annotations

import csv
import json
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from typing import Dict, List

import numpy as np
import pytest
import yaml

from aerograsp import cli, io

from independent_checker import gripper_offset, quaternion_to_matrix
from mission_checker import check_mission

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"
FIGURES = ["fig_gripper_position.png", "fig_robot_position.png", "fig_gripper_velocity.png", "fig_orientation.png",
           "fig_side_view.png", "fig_top_view.png", "fig_overview.png"]


def simulate(scenario: Path, outdir: Path, *extra: str) -> int:
    return cli.main(["simulate", str(scenario), "-o", str(outdir), "-q", *extra])


def read_simulation_csv(path: Path) -> Dict[str, np.ndarray]:
    """simulation.csv with the csv module: every cell but task and phase must be a finite float."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [row[j] for row in body]
        columns[name] = np.array(cells) if name == "phase" else np.array([float(c) for c in cells])
        if name != "phase":
            assert np.all(np.isfinite(columns[name])), f"non-finite value in column {name}"
    return columns


def stack(columns: Dict[str, np.ndarray], names: str) -> np.ndarray:
    return np.column_stack([columns[n] for n in names.split()])


def closure_errors(sim: Dict[str, np.ndarray], gripper: dict, target: dict, t_grasp: float) -> "tuple[float, float]":
    """Max |O_G - O_T| and |v_G - v_T| over [t_grasp, t_grasp + T_g^min], O_G and v_G from the
    true pose columns (position, quaternion, body rates) and O_T from the target's known motion."""
    t = sim["t"]
    rows = (t >= t_grasp - 1e-12) & (t <= t_grasp + gripper["grasp_time_min"] + 1e-12)
    assert rows.sum() >= 50  # the closure is sampled densely enough to judge it
    R = quaternion_to_matrix(stack(sim, "qw qx qy qz")[rows])
    r_g = gripper_offset(gripper)
    o_g = stack(sim, "x y z")[rows] + R @ r_g
    v_g = stack(sim, "vx vy vz")[rows] + np.einsum("nij,nj->ni", R, np.cross(stack(sim, "p q r")[rows], r_g))
    reference = t_grasp if target.get("timing", "free") == "free" else target.get("time", 0.0)
    velocity = np.asarray(target["velocity"], float)
    o_t = np.asarray(target["position"], float) + np.outer(t[rows] - reference, velocity)
    return float(np.max(np.linalg.norm(o_g - o_t, axis=1))), float(np.max(np.linalg.norm(v_g - velocity, axis=1)))


def png_size(path: Path) -> "tuple[int, int]":
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def paper_a_run(tmp_path_factory):
    outdir = tmp_path_factory.mktemp("paper_a") / "sim"
    assert simulate(EXAMPLES / "paper_a.yaml", outdir) == 0
    return outdir


def test_paper_a_nominal_grasps_within_1cm(paper_a_run):
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    summary = json.loads((paper_a_run / "simulation.json").read_text())
    plan = json.loads((paper_a_run / "plan.json").read_text())
    sim = read_simulation_csv(paper_a_run / "simulation.csv")
    position_error, velocity_error = closure_errors(sim, scenario["gripper"], scenario["target"], plan["t_grasp"])
    assert position_error <= 0.01
    assert velocity_error <= 0.10
    assert summary["success"] is True and summary["grasps"][0]["success"] is True
    # The CSV samples the closure more sparsely than the simulator judges it.
    assert position_error <= summary["grasps"][0]["max_position_error"] + 1e-9 <= 0.01 + 1e-9
    # The gripper columns are O_G of the pose columns, and the vehicle ends on the goal.
    R = quaternion_to_matrix(stack(sim, "qw qx qy qz"))
    o_g = stack(sim, "x y z") + R @ gripper_offset(scenario["gripper"])
    assert np.max(np.abs(o_g - stack(sim, "gripper_x gripper_y gripper_z"))) <= 1e-9
    assert np.linalg.norm(stack(sim, "x y z")[-1] - scenario["goal"]["position"]) <= 0.01
    # The rotors never leave their bounds; saturation_time counts the clamped rows.
    w = stack(sim, "w1 w2 w3 w4")
    vehicle = plan["vehicle"]
    assert w.min() >= vehicle["rotor_speed_min"] - 1e-9 and w.max() <= vehicle["rotor_speed_max"] + 1e-9
    assert set(np.unique(sim["saturated"])) <= {0.0, 1.0}
    assert set(sim["phase"]) <= {"transfer_in", "grasp", "transfer_out", "hold"}
    assert summary["options"]["mass_scale"] == 1.0 and summary["options"]["sensor_noise"] is False


@pytest.mark.parametrize("name, limit", [("paper_b", 0.01), ("paper_a_robust", None)])
def test_other_examples_grasp(name, limit, tmp_path):
    """(b) nominal within 1 cm; (a) planned with a 10 % margin and flown 5 % heavier, with
    20 ms motor lag and sensor noise, within the capture tolerance."""
    scenario = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    assert simulate(EXAMPLES / f"{name}.yaml", tmp_path, "--no-figures", "--require-success") == 0
    summary = json.loads((tmp_path / "simulation.json").read_text())
    plan = json.loads((tmp_path / "plan.json").read_text())
    position_error, velocity_error = closure_errors(read_simulation_csv(tmp_path / "simulation.csv"),
                                                    scenario["gripper"], scenario["target"], plan["t_grasp"])
    options = summary["options"]
    assert position_error <= (options["capture_position_tolerance"] if limit is None else limit)
    assert velocity_error <= options["capture_velocity_tolerance"]
    if limit is None:  # the mismatch really was simulated
        assert options["mass_scale"] == 1.05 and options["motor_time_constant"] == 0.02 and options["sensor_noise"]
        assert summary["plan"]["rotor_speed_margin"] == 0.1


def test_figures_are_non_empty_pngs(paper_a_run):
    for name in FIGURES:
        width, height = png_size(paper_a_run / name)
        assert width >= 400 and height >= 300, name
        assert (paper_a_run / name).stat().st_size > 10_000, name  # drawn, not blank


def test_plan_reuse_flies_the_same_plan(paper_a_run, tmp_path):
    assert simulate(EXAMPLES / "paper_a.yaml", tmp_path / "again", "--plan", str(paper_a_run), "--no-figures") == 0
    first = json.loads((paper_a_run / "plan.json").read_text())
    second = json.loads((tmp_path / "again" / "plan.json").read_text())
    for key in ("total_time", "maneuver", "t_grasp", "grasp_duration", "transfer_in_time", "transfer_out_time",
                "maneuver_parameters", "rotor_speed_range"):
        assert second[key] == first[key], key
    a = json.loads((paper_a_run / "simulation.json").read_text())
    b = json.loads((tmp_path / "again" / "simulation.json").read_text())
    assert b["plan"]["source"] == str(paper_a_run) and a["plan"]["source"] == "planned"
    assert b["grasps"] == a["grasps"] and b["max_tracking_error"] == a["max_tracking_error"]


def test_plan_of_another_scenario_is_refused(paper_a_run, tmp_path, capsys):
    assert simulate(EXAMPLES / "paper_b.yaml", tmp_path / "out", "--plan", str(paper_a_run), "--no-figures") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: plan.json"), err


def test_mission_example_succeeds_at_every_task(tmp_path):
    scenario = yaml.safe_load((EXAMPLES / "mission_two_pick_place.yaml").read_text())
    scenario["planner"]["sample_rate"] = 1000  # the 1 kHz independent check of the plan
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(scenario))
    outdir = tmp_path / "sim"
    assert simulate(path, outdir, "--require-success") == 0

    plan = json.loads((outdir / "plan.json").read_text())
    report = check_mission(io.read_trajectory_csv(outdir / "trajectory.csv"), plan, scenario)
    assert report.failures == []
    assert [t["action"] for t in plan["tasks"]] == ["grasp", "release", "grasp", "release"]

    summary = json.loads((outdir / "simulation.json").read_text())
    sim = read_simulation_csv(outdir / "simulation.csv")
    assert summary["success"] is True and len(summary["grasps"]) == 4
    tolerance = summary["options"]["capture_position_tolerance"]
    for k, (task, entry, event) in enumerate(zip(scenario["tasks"], plan["tasks"], summary["grasps"])):
        assert event["success"] is True and event["action"] == task.get("action", "grasp")
        position_error, velocity_error = closure_errors(sim, scenario["gripper"], task["target"], entry["t_grasp"])
        assert position_error <= tolerance, f"task {k}"
        assert velocity_error <= summary["options"]["capture_velocity_tolerance"], f"task {k}"
    assert sorted(set(sim["task"])) == [0.0, 1.0, 2.0, 3.0]
    for name in FIGURES:
        assert png_size(outdir / name)[0] > 0


def test_mission_checker_catches_a_grasp_against_the_wrong_carrier(tmp_path):
    scenario = yaml.safe_load((EXAMPLES / "mission_two_pick_place.yaml").read_text())
    assert cli.main(["plan", str(EXAMPLES / "mission_two_pick_place.yaml"), "-o", str(tmp_path), "-q"]) == 0
    csv_columns = io.read_trajectory_csv(tmp_path / "trajectory.csv")
    plan = json.loads((tmp_path / "plan.json").read_text())
    assert check_mission(csv_columns, plan, scenario).failures == []
    wrong = json.loads(json.dumps(scenario))
    wrong["tasks"][1]["target"], wrong["tasks"][3]["target"] = scenario["tasks"][3]["target"], scenario["tasks"][1]["target"]
    failures = check_mission(csv_columns, plan, wrong).failures
    assert any(f.startswith("task 1: grasp position error") for f in failures)
    assert any(f.startswith("task 3: grasp position error") for f in failures)


def test_a_failed_grasp_is_a_result_unless_success_is_required(tmp_path, capsys):
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    # A 4 N side gust over the whole flight pushes the gripper off the target.
    scenario["simulation"] = {"gust": {"start": 0.0, "duration": 10.0, "force": [4.0, 0.0, 0.0]}}
    path = tmp_path / "gust.yaml"
    path.write_text(yaml.safe_dump(scenario))
    assert cli.main(["simulate", str(path), "-o", str(tmp_path / "a"), "--no-figures"]) == 0
    assert "simulation FAILED" in capsys.readouterr().out
    summary = json.loads((tmp_path / "a" / "simulation.json").read_text())
    assert summary["success"] is False and summary["grasps"][0]["success"] is False
    assert summary["grasps"][0]["max_position_error"] > summary["options"]["capture_position_tolerance"]
    assert simulate(path, tmp_path / "b", "--no-figures", "--require-success", "--plan", str(tmp_path / "a")) == 4


def test_a_flight_that_touches_the_ground_fails_though_its_grasp_held(tmp_path, capsys):
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    # 0.9 kg picked up by a 1 kg vehicle of thrust-to-weight 1.98: it cannot carry it and sinks.
    scenario["simulation"] = {"payload_mass": 0.9}
    path = tmp_path / "heavy.yaml"
    path.write_text(yaml.safe_dump(scenario))
    assert simulate(path, tmp_path / "a", "--no-figures") == 0
    summary = json.loads((tmp_path / "a" / "simulation.json").read_text())
    assert summary["grasps"][0]["success"] is True
    assert summary["success"] is False
    # The contact, judged from simulation.csv alone: the first row with O_B below the
    # ground, or O_G below it outside the closure (the record is at 200 Hz, the check at
    # the controller's 1 kHz: the contact comes at most one record interval earlier).
    sim = read_simulation_csv(tmp_path / "a" / "simulation.csv")
    outside = sim["phase"] != "grasp"
    below = (sim["z"] < 0.0) | (outside & (sim["gripper_z"] < 0.0))
    assert below.any()
    first = float(sim["t"][np.argmax(below)])
    contact = summary["ground"]["contact_time"]
    assert first - 1.0 / 200.0 - 1e-9 <= contact <= first
    assert summary["ground"]["min_body_height"] == pytest.approx(float(sim["z"].min()), abs=0.05)
    assert cli.main(["simulate", str(path), "-o", str(tmp_path / "b"), "--no-figures", "--require-success",
                     "--plan", str(tmp_path / "a")]) == 4
    assert f"the vehicle touched the ground at t = {contact:.3f} s" in capsys.readouterr().out


def _paper_a_with(block: dict) -> dict:
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    for dotted, value in block.items():
        node = scenario
        keys = dotted.split(".")
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    return scenario


@pytest.mark.parametrize("changes, flags, field", [
    ({}, ["--mass-scale", "0"], "--mass-scale"),
    ({}, ["--motor-lag", "-0.01"], "--motor-lag"),
    ({}, ["--seed", "-1"], "--seed"),
    ({}, ["--rotor-speed-margin", "0.5"], "--rotor-speed-margin"),
    ({"simulation.physics_rate": 100}, [], "simulation.physics_rate"),
    ({"simulation.physics_rate": 1.0e9, "simulation.control_rate": 1000}, [], "simulation.physics_rate"),  # hours
    ({"simulation.hold_time": 1.0e7}, [], "simulation.hold_time"),  # rows beyond memory
    ({"simulation.foo": 1}, [], "simulation.foo"),
    ({"simulation.noise.position": -1.0}, [], "simulation.noise.position"),
    ({"simulation.gains.attitude": [8.0, -1.0, 3.0]}, [], "simulation.gains.attitude[1]"),
    ({"simulation.sensor_noise": 1}, [], "simulation.sensor_noise"),
    ({"planner.rotor_speed_margin": 0.46}, [], "planner.rotor_speed_margin"),
    ({"tasks": [{"target": {"position": [0, 0, 0.478], "velocity": [0, 1, 0]}}]}, [], "target"),
])
def test_bad_options_exit_2_naming_the_option(changes, flags, field, tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_paper_a_with(changes)))
    assert simulate(path, tmp_path / "out", "--no-figures", *flags) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {field}"), err


def test_mission_format_errors_name_the_task(tmp_path, capsys):
    mission = yaml.safe_load((EXAMPLES / "mission_two_pick_place.yaml").read_text())
    cases = []
    no_goal = json.loads(json.dumps(mission))
    del no_goal["tasks"][0]["goal"]
    cases.append((no_goal, "tasks[0].goal"))
    last_goal = json.loads(json.dumps(mission))
    last_goal["tasks"][-1]["goal"] = {"position": [0, 0, 3], "yaw": 0.0}
    cases.append((last_goal, "tasks[3].goal"))
    bad_action = json.loads(json.dumps(mission))
    bad_action["tasks"][2]["action"] = "drop"
    cases.append((bad_action, "tasks[2].action"))
    typo = json.loads(json.dumps(mission))
    typo["tasks"][1]["target"]["velocty"] = [0, 0, 0]
    cases.append((typo, "tasks[1].target.velocty"))
    for scenario, field in cases:
        path = tmp_path / "m.yaml"
        path.write_text(yaml.safe_dump(scenario))
        assert cli.main(["plan", str(path), "-o", str(tmp_path / "out"), "-q"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {field}"), (field, err)


def test_the_console_script_reports_bad_flags_in_one_line(tmp_path):
    exe = shutil.which("aerograsp")
    cmd: List[str] = [exe] if exe else [sys.executable, "-m", "aerograsp.cli"]
    proc = subprocess.run(cmd + ["simulate", str(EXAMPLES / "paper_a.yaml"), "-o", str(tmp_path), "-q",
                                 "--mass-scale", "0"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("error: --mass-scale") and "Traceback" not in proc.stderr


def test_help_documents_the_exit_codes(capsys):
    assert cli.main(["simulate", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())  # the help is wrapped to the terminal's width
    for text in ("--plan", "--require-success", "--mass-scale", "--motor-lag", "--noise", "--seed", "--payload-mass",
                 "--rotor-speed-margin", "exit codes", "4 a grasp"):
        assert text in out, text
