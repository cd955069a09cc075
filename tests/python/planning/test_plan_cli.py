"""`aerograsp plan` end to end: both paper examples and seeded random scenarios, checked by
the independent checker; infeasible and malformed requests and their exit codes."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from aerograsp import cli, io

from independent_checker import check_plan

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"


def run_plan(scenario_path: Path, outdir: Path, *extra: str) -> int:
    return cli.main(["plan", str(scenario_path), "-o", str(outdir), "-q", *extra])


def load_outputs(outdir: Path):
    return io.read_trajectory_csv(outdir / "trajectory.csv"), json.loads((outdir / "plan.json").read_text())


@pytest.mark.parametrize("name", ["paper_a", "paper_b"])
def test_paper_examples_pass_the_independent_checker(name, tmp_path):
    scenario = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    scenario.setdefault("planner", {})["sample_rate"] = 1000  # the 1 kHz independent check
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(scenario))
    assert run_plan(path, tmp_path / "out") == 0
    csv, plan = load_outputs(tmp_path / "out")
    report = check_plan(csv, plan, scenario)
    assert report.failures == []
    for c in plan["candidates"]:
        if c["status"] == "ok" and c["initial_guess_total_time"] is not None:
            assert c["total_time"] <= c["initial_guess_total_time"] + 1e-9
    assert plan["total_time"] < 10.0


def random_scenario(rng: np.random.Generator, index: int) -> dict:
    """A seeded random problem: hover or moving boundary states, free or fixed timing."""
    def state(z_lo: float) -> dict:
        s = {"position": [float(v) for v in rng.uniform([-4, -4, z_lo], [4, 4, z_lo + 2])],
             "yaw": float(rng.uniform(-math.pi, math.pi))}
        if rng.random() < 0.5:  # non-hovering boundary
            s["velocity"] = [float(v) for v in rng.uniform(-1.5, 1.5, 3)]
            s["acceleration"] = [float(v) for v in rng.uniform(-1.5, 1.5, 3)]
            s["jerk"] = [float(v) for v in rng.uniform(-1.0, 1.0, 3)]
            s["yaw_rate"] = float(rng.uniform(-0.5, 0.5))
        return s

    scenario = {
        "name": f"random-{index}",
        "gripper": {"alpha": float(rng.uniform(-math.pi, math.pi)), "beta": float(rng.uniform(2.2, 2.9)),
                    "rho": float(rng.uniform(0.25, 0.45)), "grasp_time_min": float(rng.uniform(0.3, 0.7))},
        "start": state(2.0),
        "goal": state(2.0),
        "target": {"position": [float(v) for v in rng.uniform([-2, -2, 0.2], [2, 2, 1.0])],
                   "velocity": [float(v) for v in rng.uniform([-1, -1, -0.2], [1, 1, 0.2])]},
        "planner": {"sample_rate": 1000, "max_evaluations": 40},
    }
    if index % 4 == 3:  # fixed timing: the target is at `position` at t = 2 s, seen in [1, 12] s
        # ... while it is above the ground (a sinking target reaches z = 0 at 2 s + z / -v_z).
        z, vz = scenario["target"]["position"][2], scenario["target"]["velocity"][2]
        end = min(12.0, 2.0 + z / -vz) if vz < 0.0 else 12.0
        scenario["target"].update({"timing": "fixed", "time": 2.0, "window": [1.0, end]})
    return scenario


def test_random_scenarios_pass_the_independent_checker(tmp_path):
    rng = np.random.default_rng(20121007)
    feasible = 0
    for i in range(52):
        scenario = random_scenario(rng, i)
        path = tmp_path / f"s{i}.yaml"
        path.write_text(yaml.safe_dump(scenario))
        code = run_plan(path, tmp_path / f"out{i}")
        assert code in (0, 3), f"scenario {i}: exit {code}"
        if code == 3:
            plan = json.loads((tmp_path / f"out{i}" / "plan.json").read_text())
            assert plan["status"] == "infeasible" and plan["reason"]
            continue
        csv, plan = load_outputs(tmp_path / f"out{i}")
        report = check_plan(csv, plan, scenario)
        assert report.failures == [], f"scenario {i}: {report.failures}"
        for c in plan["candidates"]:
            if c["status"] == "ok" and c["initial_guess_total_time"] is not None:
                assert c["total_time"] <= c["initial_guess_total_time"] + 1e-9, f"scenario {i}: slower than guess"
        feasible += 1
        shutil.rmtree(tmp_path / f"out{i}")
    assert feasible >= 50


def _example_with(**changes) -> dict:
    scenario = yaml.safe_load((EXAMPLES / "paper_a.yaml").read_text())
    for dotted, value in changes.items():
        block = scenario
        keys = dotted.split("__")
        for k in keys[:-1]:
            block = block.setdefault(k, {})
        block[keys[-1]] = value
    return scenario


def run_cli_process(scenario: "dict | str", tmp_path: Path):
    path = tmp_path / "s.yaml"
    path.write_text(scenario if isinstance(scenario, str) else yaml.safe_dump(scenario))
    exe = shutil.which("aerograsp")
    cmd = [exe] if exe else [sys.executable, "-m", "aerograsp.cli"]
    return subprocess.run(cmd + ["plan", str(path), "-o", str(tmp_path / "out"), "-q"], capture_output=True, text=True)


@pytest.mark.parametrize("changes, reason", [
    ({"goal__acceleration": [0.0, 0.0, 25.0]}, "goal"),                 # needs more thrust than the rotors give
    ({"target__velocity": [0.0, 2000.0, 0.0], "planner__max_evaluations": 3}, "transfer"),  # too fast to follow
    ({"target__timing": "fixed", "target__time": 0.0, "target__window": [0.0, 0.8]}, "window"),  # cannot get there in time
])
def test_infeasible_requests_exit_3_with_a_reason(changes, reason, tmp_path):
    proc = run_cli_process(_example_with(**changes), tmp_path)
    assert proc.returncode == 3, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("infeasible: ")
    assert reason in lines[0]
    assert "Traceback" not in proc.stderr
    assert json.loads((tmp_path / "out" / "plan.json").read_text())["status"] == "infeasible"


@pytest.mark.parametrize("text_or_changes, field", [
    ({"start__postion": [0, 4, 3]}, "start.postion"),
    ({"vehicle__mass": -1.0}, "vehicle.mass"),
    ({"vehicle__rotor_speed_min": 950.0}, "vehicle.rotor_speed_min"),
    ({"gripper__rho": ".nan"}, "gripper.rho"),
    ({"planner__maneuvers": ["spiral"]}, "planner.maneuvers[0]"),
    ({"target__timing": "sometimes"}, "target.timing"),
    ({"target__window": [0, 1]}, "target.window"),   # window needs fixed timing
    ({"planner__global_strategy": "annealing"}, "planner.global_strategy"),
    ({"planner__polish_extra_control_points": 9}, "planner.polish_extra_control_points"),
    ({"planner__polish_extra_yaw_control_points": -1}, "planner.polish_extra_yaw_control_points"),
    ({"planner__transfer_shape_search": "newton"}, "planner.transfer_shape_search"),
    ({"planner__polish_max_rotor_acceleration": -1.0}, "planner.polish_max_rotor_acceleration"),
    ({"planner__polish_max_end_angular_acceleration_jump": "8"}, "planner.polish_max_end_angular_acceleration_jump"),
    ({"planner__polish_bounded_extra_control_points": 9}, "planner.polish_bounded_extra_control_points"),
    ("gripper: [1, 2\n", "scenario"),                 # not YAML at all
    ("- 1\n", "scenario"),                           # YAML, but a list, not the scenario's blocks
    ({"planner__sample_rate": 2.0e4}, "planner.sample_rate"),  # rows beyond memory on a long plan
    ({"gripper__rho": "0.35"}, "gripper.rho"),        # a quoted number is text
])
def test_malformed_scenarios_exit_2_naming_the_key(text_or_changes, field, tmp_path):
    scenario = text_or_changes if isinstance(text_or_changes, str) else _example_with(**text_or_changes)
    if not isinstance(scenario, str):
        scenario = yaml.safe_dump(scenario).replace("'.nan'", ".nan")
    proc = run_cli_process(scenario, tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_missing_required_key_and_missing_file(tmp_path):
    scenario = _example_with()
    del scenario["goal"]
    proc = run_cli_process(scenario, tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith("error: goal")
    assert cli.main(["plan", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "o"), "-q"]) == 2


def checked_total_time(scenario: dict, outdir: Path) -> float:
    """Plan ``scenario`` with the CLI into ``outdir``; its total time, once the independent checker passes it."""
    path = outdir.with_suffix(".yaml")
    path.write_text(yaml.safe_dump(scenario))
    assert run_plan(path, outdir) == 0
    csv, plan = load_outputs(outdir)
    assert check_plan(csv, plan, scenario).failures == []
    return plan["total_time"]


def test_search_settings_reach_the_planner(tmp_path):
    # The paper's configuration (local search from the guess, minimal splines) is never
    # faster than the default global search with richer transfers.
    paper = _example_with(planner__global_strategy="none", planner__polish_extra_control_points=0,
                          planner__max_evaluations=60)
    default = _example_with(planner__max_evaluations=60)
    assert checked_total_time(default, tmp_path / "default") <= checked_total_time(paper, tmp_path / "paper") + 1e-9


def test_exponent_numbers_are_numbers(tmp_path):
    # YAML 1.1 (PyYAML's own reading) takes 35e-2 and 2e2 for text; the scenario reader takes
    # them as YAML 1.2 and JSON do. The plan written must be the one of the plain numbers.
    plain = _example_with(planner__max_evaluations=10)
    text = yaml.safe_dump(plain).replace("rho: 0.35", "rho: 35e-2").replace("sample_rate: 200", "sample_rate: 2e2")
    assert "35e-2" in text and "2e2" in text and yaml.safe_load(text)["gripper"]["rho"] == "35e-2"
    (tmp_path / "exp.yaml").write_text(text)
    (tmp_path / "plain.yaml").write_text(yaml.safe_dump(plain))
    assert run_plan(tmp_path / "exp.yaml", tmp_path / "exp") == 0
    assert run_plan(tmp_path / "plain.yaml", tmp_path / "plain") == 0
    assert (tmp_path / "exp" / "trajectory.csv").read_bytes() == (tmp_path / "plain" / "trajectory.csv").read_bytes()


def test_sample_rate_bound_holds_in_the_core_too():
    # The C++ sampler refuses the rate itself: a caller of the bindings skips the scenario's check.
    from aerograsp import _core, planning
    from aerograsp.scenario import parse_scenario
    result = planning.plan(parse_scenario(_example_with(planner__max_evaluations=10)))
    duration = result.plan.total_time
    times = _core.plan_sample_times(result.plan, _core.MAX_SAMPLE_RATE)
    assert len(times) >= duration * _core.MAX_SAMPLE_RATE
    with pytest.raises(_core.InvalidParameterError, match="planner.sample_rate"):
        _core.plan_sample_times(result.plan, _core.MAX_SAMPLE_RATE * 1.5)


def test_transfer_bounds_reach_the_planner(tmp_path):
    # The scenario's keys for the certified transfer bounds (docs/transfers.md, "Fourth pass"):
    # they reach the core's options, null is off, and bounded levels (kept only when shorter,
    # after the unbounded polish) never lengthen the plan; the independent checker passes it.
    from aerograsp.planning import planner_options
    from aerograsp.scenario import parse_scenario
    bounded = _example_with(planner__max_evaluations=60, planner__polish_max_end_angular_acceleration_jump=8.0,
                            planner__polish_max_rotor_acceleration=None, planner__polish_bounded_extra_control_points=1)
    options = planner_options(parse_scenario(bounded))
    assert options.polish_max_end_angular_acceleration_jump == 8.0
    assert math.isinf(options.polish_max_rotor_acceleration) and options.polish_bounded_extra_control_points == 1
    default = _example_with(planner__max_evaluations=60)
    assert checked_total_time(bounded, tmp_path / "bounded") <= checked_total_time(default, tmp_path / "default") + 1e-9


def test_json_scenario_is_accepted(tmp_path):
    scenario = _example_with(planner__max_evaluations=10)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(scenario))
    assert run_plan(path, tmp_path / "out") == 0
    csv, plan = load_outputs(tmp_path / "out")
    assert check_plan(csv, plan, scenario).failures == []


def test_help_explains_every_option(capsys):
    assert cli.main(["--help"]) == 0
    assert "plan" in capsys.readouterr().out
    assert cli.main(["plan", "--help"]) == 0
    out = capsys.readouterr().out
    for option in ("--output", "--quiet", "--sample-rate", "--progress"):
        assert option in out
