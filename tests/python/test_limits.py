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

ROOT = Path(__file__).resolve().parents[2]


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
