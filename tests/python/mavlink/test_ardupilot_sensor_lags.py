"""The EKF's sensor lags on an ArduPilot SITL (``fly --configure-autopilot``'s sensor table).

The expected values are written out from the SITL's own parameters (SIM_GPS1_LAG_MS 100 ms,
SIM_BARO_DELAY 0 ms on ../shared/sitl/ardupilot) plus the 15 ms a fix takes on top of that
to reach the EKF (measured, docs/flying-ardupilot.md), not recomputed with the table's code.
"""
from __future__ import annotations

import pytest

from aerograsp.mavlink.autopilot.ardupilot import ardupilot_sensor_needs
from aerograsp.mavlink.autopilot.parameters import EQUALS, ParameterNeed, unmet
from aerograsp.mavlink.autopilot.profiles import ARDUPILOT, PX4


def reader(values):
    """A vehicle's parameters: the value, None for a parameter it does not have."""
    asked = []

    def read(name):
        asked.append(name)
        return values.get(name)
    read.asked = asked
    return read


def test_a_sitl_gets_its_simulated_gps_and_barometer_lags():
    needs = ardupilot_sensor_needs(reader({"SIM_GPS1_LAG_MS": 100.0, "SIM_BARO_DELAY": 0.0}))
    assert [(n.name, n.relation, n.value) for n in needs] == [
        ("GPS1_DELAY_MS", EQUALS, 115.0), ("EK3_HGT_DELAY", EQUALS, 0.0)]
    assert all(n.advisory for n in needs)
    assert "SIM_GPS1_LAG_MS 100" in needs[0].why


def test_older_sitl_builds_name_the_gps_lag_without_the_instance_number():
    needs = ardupilot_sensor_needs(reader({"SIM_GPS_LAG_MS": 200.0, "SIM_BARO_DELAY": 30.0}))
    assert [(n.name, n.value) for n in needs] == [("GPS_DELAY_MS", 215.0),
                                                 ("EK3_HGT_DELAY", 30.0)]


def test_a_real_vehicle_is_asked_nothing_after_the_gps_lag_probes():
    read = reader({"SIM_BARO_DELAY": 0.0})  # even a stray SIM_ parameter alone is not a SITL's GPS
    assert ardupilot_sensor_needs(read) == []
    assert read.asked == ["SIM_GPS1_LAG_MS", "SIM_GPS_LAG_MS"]


def test_an_equality_need_is_met_only_by_its_value_and_writes_it():
    need = ParameterNeed("GPS1_DELAY_MS", EQUALS, 115.0, "lag", advisory=True)
    assert need.met_by(115.0) and not need.met_by(0.0) and not need.met_by(120.0)
    assert need.target(0.0) == 115.0
    assert need.configurable()
    assert need.describe() == "GPS1_DELAY_MS == 115"
    assert unmet([need], {"GPS1_DELAY_MS": 0.0}) == [(need, 0.0)]


@pytest.mark.parametrize("profile, has_table", [(ARDUPILOT, True), (PX4, False)])
def test_only_the_ardupilot_profile_has_a_sensor_table(profile, has_table):
    assert (profile.sensor_table is not None) == has_table
