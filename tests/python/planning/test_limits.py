"""The flight envelope from Python: FlightLimits validation, the vehicle preset registry and
the scenario's ``limits:`` block over a preset's limits."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

import aerograsp as ag
from aerograsp import planning
from aerograsp.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[3]


def paper_a() -> dict:
    return yaml.safe_load((ROOT / "examples" / "paper_a.yaml").read_text())


def test_flight_limits_defaults_and_validation():
    limits = ag.FlightLimits()
    limits.validate()
    assert limits.ground == 0.0 and limits.ground_clearance == pytest.approx(0.2)
    assert math.isinf(limits.max_tilt) and not limits.limits_motion() and not limits.has_geofence()
    limits.max_tilt = -0.1
    with pytest.raises(ag.InvalidParameterError) as err:
        limits.validate()
    assert err.value.field == "limits.max_tilt"


def test_vehicle_preset_registry():
    names = ag.vehicle_preset_names()
    assert names[0] == "default"
    preset = ag.vehicle_preset("default")
    assert preset.vehicle.mass == ag.default_vehicle().mass
    assert preset.limits.ground == 0.0
    with pytest.raises(ag.InvalidParameterError) as err:
        ag.vehicle_preset("nope")
    assert err.value.field == "vehicle.preset" and "default" in str(err.value)


def test_scenario_limits_block_overrides_the_preset_and_reaches_the_problem():
    data = paper_a()
    data["limits"] = {"ground": -0.5, "ground_clearance": 0.3, "max_tilt": 0.7, "max_speed": 6,
                      "max_vertical_acceleration": {"up": 4, "down": 3}, "geofence": {"min": [-10, -10, None],
                                                                                    "max": [10, 10, 8]}}
    scenario = parse_scenario(data)
    problem, _ = planning.problem_from_scenario(scenario)
    lim = problem.limits
    assert (lim.ground, lim.ground_clearance, lim.max_tilt, lim.max_speed) == (-0.5, 0.3, 0.7, 6.0)
    assert (lim.max_vertical_acceleration_up, lim.max_vertical_acceleration_down) == (4.0, 3.0)
    assert list(lim.geofence_max) == [10, 10, 8] and math.isinf(lim.geofence_min[2]) and lim.geofence_min[2] < 0
    assert math.isinf(lim.max_jerk)  # not set: the preset's (off)
    data["limits"] = {"max_vertical_acceleration": 5}
    lim = planning.problem_from_scenario(parse_scenario(data))[0].limits
    assert lim.max_vertical_acceleration_up == lim.max_vertical_acceleration_down == 5.0
    assert lim.ground == 0.0 and lim.ground_clearance == pytest.approx(0.2)


@pytest.mark.parametrize("block, field", [
    ({"max_tilt": 0}, "limits.max_tilt"),
    ({"max_speed": "fast"}, "limits.max_speed"),
    ({"max_tilt": 4.0}, "limits.max_tilt"),
    ({"ground_clearance": -1}, "limits.ground_clearance"),
    ({"geofence": {"min": [0, 0, 0], "max": [-1, 5, 5]}}, "limits.geofence"),
    ({"geofence": {"min": [0, 0]}}, "limits.geofence.min"),
    ({"max_vertical_acceleration": {"upp": 3}}, "limits.max_vertical_acceleration.upp"),
    ({"max_jerks": 3}, "limits.max_jerks"),
])
def test_bad_limits_name_their_field(block, field):
    data = paper_a()
    data["limits"] = block
    with pytest.raises(ag.InvalidParameterError) as err:
        parse_scenario(data)
    assert err.value.field == field


def test_unknown_preset_lists_the_available_ones():
    data = paper_a()
    data["vehicle"] = {"preset": "unknown_copter"}
    with pytest.raises(ag.InvalidParameterError) as err:
        parse_scenario(data)
    assert err.value.field == "vehicle.preset" and "default" in str(err.value)


def test_start_below_the_clearance_is_bad_input():
    data = paper_a()
    data["start"]["position"] = [0, 4, 0.1]
    with pytest.raises(ag.InvalidParameterError) as err:
        planning.problem_from_scenario(parse_scenario(data))
    assert err.value.field == "start.position"


def test_sinking_target_is_bad_input_naming_the_target():
    data = paper_a()
    data["target"]["velocity"] = [0, 0, -20]  # issue 10's third case
    with pytest.raises(ag.InvalidParameterError) as err:
        planning.problem_from_scenario(parse_scenario(data))
    assert err.value.field == "target.position"


# ---- plans inside the envelope, judged by the independent checker -------------------------
import json  # noqa: E402
import shutil  # noqa: E402

import numpy as np  # noqa: E402

from aerograsp import cli, io  # noqa: E402

from independent_checker import check_plan, envelope_peaks, scenario_limits  # noqa: E402


def run_plan(scenario: dict, outdir: Path) -> int:
    path = outdir.with_suffix(".yaml")
    path.write_text(yaml.safe_dump(scenario))
    return cli.main(["plan", str(path), "-o", str(outdir), "-q"])


def fast_search(scenario: dict, evaluations: int = 30) -> dict:
    scenario.setdefault("planner", {}).update({"sample_rate": 1000, "max_evaluations": evaluations,
                                               "global_strategy": "none", "polish_extra_control_points": 0})
    return scenario


@pytest.mark.parametrize("speed", [10.0, 50.0])
def test_issue_fast_targets_stay_above_ground_or_name_the_limit(speed, tmp_path):
    scenario = fast_search(paper_a())
    scenario["target"]["velocity"] = [0, speed, 0]
    code = run_plan(scenario, tmp_path / "out")
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert code in (0, 3)
    if code == 3:
        assert "limit" in plan["reason"] or "rotor" in plan["reason"]
        return
    csv = io.read_trajectory_csv(tmp_path / "out" / "trajectory.csv")
    report = check_plan(csv, plan, scenario)
    assert report.failures == []
    assert report.numbers["envelope_min_body_height"] >= 0.2 - 1e-3


def test_issue_sinking_target_exits_2_naming_the_target(tmp_path, capsys):
    scenario = fast_search(paper_a())
    scenario["target"]["velocity"] = [0, 0, -20]
    assert run_plan(scenario, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert "target.position" in err and "ground" in err


def random_limited_scenario(rng: np.random.Generator, index: int) -> dict:
    """Paper (a) with a random target (some fast enough to pull the unconstrained plan
    underground: low and up to 8 m/s) and a random envelope."""
    scenario = fast_search(paper_a(), 25)
    speed = float(rng.uniform(0.5, 8.0))
    heading = float(rng.uniform(-math.pi, math.pi))
    scenario["target"]["position"] = [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(0.1, 0.8))]
    scenario["target"]["velocity"] = [speed * math.cos(heading), speed * math.sin(heading), float(rng.uniform(-0.1, 0.2))]
    limits = {"ground_clearance": float(rng.uniform(0.1, 0.3))}
    if index % 2 == 0:
        limits["max_tilt"] = float(rng.uniform(0.5, 0.9))
    if index % 3 == 0:
        limits["max_speed"] = float(rng.uniform(6.0, 12.0))
    if index % 3 == 1:
        limits["max_horizontal_acceleration"] = float(rng.uniform(6.0, 10.0))
        limits["max_vertical_acceleration"] = {"up": float(rng.uniform(4, 8)), "down": float(rng.uniform(4, 8))}
    if index % 4 == 3:
        limits["max_body_rate"] = float(rng.uniform(4.0, 8.0))
        limits["max_jerk"] = float(rng.uniform(60.0, 120.0))
    if index % 4 == 1:
        limits["geofence"] = {"min": [-30, -30, None], "max": [30, 30, 8]}
    scenario["limits"] = limits
    return scenario


def test_random_envelopes_pass_the_independent_checker(tmp_path):
    rng = np.random.default_rng(1010)
    feasible, bound = 0, 0
    for i in range(12):
        scenario = random_limited_scenario(rng, i)
        out = tmp_path / f"out{i}"
        code = run_plan(scenario, out)
        assert code in (0, 3), f"scenario {i}: exit {code}"
        plan = json.loads((out / "plan.json").read_text())
        if code == 3:
            assert plan["reason"], f"scenario {i}"
            continue
        csv = io.read_trajectory_csv(out / "trajectory.csv")
        report = check_plan(csv, plan, scenario)
        assert report.failures == [], f"scenario {i}: {report.failures}"
        feasible += 1
        # How close the plan runs to its binding limit: some plans must be held by one.
        bound += plan["envelope"]["max_violation"] > -0.02
        shutil.rmtree(out)
    assert feasible >= 8
    assert bound >= 2


def test_figures_mark_the_ground():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerograsp import plots

    n = 50
    t = np.linspace(0.0, 2.0, n)
    position = np.stack([np.zeros(n), np.linspace(4, -4, n), np.full(n, 2.0)], axis=1)
    flight = plots.Flight(t=t, position=position, reference_position=position, rotation=np.tile(np.eye(3), (n, 1, 1)),
                          gripper=position - [0, 0, 0.3], gripper_velocity=np.zeros((n, 3)),
                          target_velocity=np.zeros((n, 3)), euler=np.zeros((n, 3)), closure=np.zeros(n),
                          intervals=[(0.9, 1.4, "grasp")], carriers=[], arm_length=0.23, ground=-0.75)
    for draw in (plots.draw_side_view, plots.draw_robot_position, plots.draw_gripper_position):
        fig, ax = plt.subplots()
        draw(ax, flight)
        heights = [line.get_ydata() for line in ax.get_lines() if line.get_label().startswith("ground")]
        plt.close(fig)
        assert heights and all(np.allclose(h, -0.75) for h in heights), draw.__name__


def test_mission_tasks_stay_inside_the_envelope(tmp_path):
    """Every task of a mission is planned inside the scenario's limits (independent check of
    the whole mission's CSV; the closures excluded from the gripper's height only)."""
    scenario = yaml.safe_load((ROOT / "examples" / "mission_two_pick_place.yaml").read_text())
    scenario.setdefault("planner", {}).update({"global_strategy": "none", "polish_extra_control_points": 0,
                                               "max_evaluations": 40, "sample_rate": 1000})
    scenario["limits"] = {"ground_clearance": 0.6, "max_tilt": 0.9}
    assert run_plan(scenario, tmp_path / "out") == 0
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    csv = io.read_trajectory_csv(tmp_path / "out" / "trajectory.csv")
    lim = scenario_limits(scenario)
    peaks = envelope_peaks(csv, plan["vehicle"], plan["gripper"], lim)
    assert peaks["min_body_height"] >= 0.6 - 1e-3
    assert peaks["min_gripper_height"] >= -1e-3
    assert peaks["max_tilt"] <= 0.9 * 1.005
    assert plan["limits"]["ground_clearance"] == 0.6
    for task in plan["tasks"]:
        assert task["status"] == "ok" and task["envelope"]["min_body_height"] >= 0.6 - 1e-6


@pytest.mark.parametrize("name", ["paper_a", "paper_b"])
def test_default_planner_with_global_stage_and_full_envelope(name, tmp_path):
    """The planner as shipped (DIRECT-L global stage, richer-transfer polish) with the
    benchmark's full envelope: every limit holds on the 1 kHz CSV."""
    scenario = yaml.safe_load((ROOT / "examples" / f"{name}.yaml").read_text())
    scenario.setdefault("planner", {})["sample_rate"] = 1000
    scenario["limits"] = {"max_tilt": math.pi / 4, "max_speed": 6.0, "max_horizontal_acceleration": 8.0,
                          "max_vertical_acceleration": 8.0}
    assert run_plan(scenario, tmp_path / "out") == 0
    csv = io.read_trajectory_csv(tmp_path / "out" / "trajectory.csv")
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    report = check_plan(csv, plan, scenario)
    assert report.failures == []
    assert report.numbers["envelope_max_tilt"] <= math.pi / 4 * 1.005


#: The calm approach on the PX4 example: |r''| <= 0.3 m/s^2 over the transfer in's last second.
APPROACH = {"duration": 1.0, "max_acceleration": 0.3}


def test_the_approach_holds_on_the_csv_and_plan_json_reports_it(tmp_path):
    scenario = yaml.safe_load((ROOT / "examples" / "paper_a_px4.yaml").read_text())
    plain = run_plan(scenario, tmp_path / "plain")
    scenario["limits"]["approach"] = APPROACH
    assert plain == 0 and run_plan(scenario, tmp_path / "calm") == 0
    plans = {name: json.loads((tmp_path / name / "plan.json").read_text()) for name in ("plain", "calm")}
    csvs = {name: io.read_trajectory_csv(tmp_path / name / "trajectory.csv") for name in ("plain", "calm")}
    report = check_plan(csvs["calm"], plans["calm"], scenario)  # the independent checker, approach included
    assert report.failures == []
    calm = report.numbers["approach_max_acceleration"]
    assert calm <= 0.3 * 1.005
    from independent_checker import approach_peaks  # noqa: E402
    before = approach_peaks(csvs["plain"], plans["plain"]["t_grasp"], 1.0)["approach_max_acceleration"]
    assert before > 0.3 * 2  # without it the transfer in still turns hard in its last second
    doc = plans["calm"]
    assert doc["limits"]["approach"] == {"duration": 1.0, "max_acceleration": 0.3, "max_jerk": None}
    assert doc["limits"]["max_jerk"] == 8.0  # the example's other limits stay
    assert doc["envelope"]["approach_max_acceleration"] == pytest.approx(calm, abs=0.01)
    assert doc["envelope"]["approach_max_jerk"] > 0.0
    assert plans["plain"]["limits"]["approach"] is None and plans["plain"]["envelope"]["approach_max_jerk"] is None
    assert doc["total_time"] > plans["plain"]["total_time"]


@pytest.mark.parametrize("approach, field", [
    ({"max_acceleration": 0.3}, "limits.approach.duration"),
    ({"duration": 1.0}, "limits.approach.duration"),
    ({"duration": -1.0, "max_jerk": 2.0}, "limits.approach.duration"),
    ({"duration": 1.0, "max_acceleration": 0}, "limits.approach.max_acceleration"),
    ({"duration": 1.0, "max_jerks": 2.0}, "limits.approach.max_jerks"),
    (0.5, "limits.approach"),
])
def test_a_bad_approach_names_its_field(approach, field):
    data = paper_a()
    data["limits"] = {"approach": approach}
    with pytest.raises(ag.InvalidParameterError) as err:
        parse_scenario(data)
    assert err.value.field == field
