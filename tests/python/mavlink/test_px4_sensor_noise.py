"""EKF2 told the lag of SIH's simulated sensors on a PX4 SITL (``fly --configure-autopilot``'s sensor table).

SIH's simulated receiver and barometer stamp each sample with the simulator's own time (PX4's
``sensor_gps_sim``, ``sensor_baro_sim``; measured in docs/flying-px4.md, "Flying on SIH's own
GPS"), so the lag EKF2 is told for each is 0, written out here, not recomputed with the table's
code. Their noise is deliberately not told (told, the estimate got worse: the same page).
"""
from __future__ import annotations

from aerograsp.mavlink.autopilot.parameters import EQUALS, unmet
from aerograsp.mavlink.autopilot.profiles import PX4
from aerograsp.mavlink.autopilot.px4 import px4_sensor_needs


def reader(values):
    """A vehicle's parameters: the value, None for a parameter it does not have."""
    asked = []

    def read(name):
        asked.append(name)
        return values.get(name)
    read.asked = asked
    return read


#: ../shared/sitl/px4's switches for its simulated sensors.
SIH = {"SENS_EN_GPSSIM": 1.0, "SENS_EN_BAROSIM": 1.0}


def test_sih_is_told_that_its_simulated_sensors_have_no_lag():
    needs = px4_sensor_needs(reader(SIH))
    assert [(n.name, n.relation, n.value) for n in needs] == [("EKF2_GPS_DELAY", EQUALS, 0.0),
                                                             ("EKF2_BARO_DELAY", EQUALS, 0.0)]
    assert all(n.advisory for n in needs)  # they describe sensors: reported, never refused
    assert "SENS_EN_GPSSIM 1" in needs[0].why and "SENS_EN_BAROSIM 1" in needs[1].why


def test_nothing_is_written_on_a_fresh_sih_but_a_real_receivers_lag_is_corrected():
    needs = px4_sensor_needs(reader(SIH))
    assert unmet(needs, {"EKF2_GPS_DELAY": 0.0, "EKF2_BARO_DELAY": 0.0}) == []  # SIH's airframe: 0 already
    # PX4's default for real receivers, 110 ms, e.g. from a parameter file of a real vehicle
    assert [(n.name, v) for n, v in unmet(needs, {"EKF2_GPS_DELAY": 110.0, "EKF2_BARO_DELAY": 0.0})] == [
        ("EKF2_GPS_DELAY", 110.0)]


def test_a_simulated_barometer_alone_is_checked_alone():
    needs = px4_sensor_needs(reader({"SENS_EN_GPSSIM": 0.0, "SENS_EN_BAROSIM": 1.0}))
    assert [n.name for n in needs] == ["EKF2_BARO_DELAY"]


def test_a_vehicle_with_real_sensors_is_asked_nothing():
    read = reader({})  # a PX4 build without the simulated sensors has neither switch
    assert px4_sensor_needs(read) == []
    assert read.asked == ["SENS_EN_GPSSIM", "SENS_EN_BAROSIM"]
    assert px4_sensor_needs(reader({"SENS_EN_GPSSIM": 0.0, "SENS_EN_BAROSIM": 0.0})) == []


def test_the_px4_profile_uses_the_table():
    assert PX4.sensor_table is px4_sensor_needs
