"""EKF2 told the noise and lag of SIH's simulated sensors on a PX4 SITL (``fly --configure-autopilot``'s sensor table).

The expected values are written out from the measurements of docs/flying-px4.md ("Flying on
SIH's own GPS"): SIH's simulated GNSS height is white noise of 0.48-0.53 m (0.5 m in PX4's
``sensor_gps_sim``), and neither it nor the simulated barometer has a lag (their samples carry
the simulator's own time); not recomputed with the table's code. The barometer's noise is
deliberately not told (told, the height estimate drifted: the same page).
"""
from __future__ import annotations

from aerograsp.mavlink.autopilot.parameters import AT_MOST, EQUALS, unmet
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


#: ../shared/sitl/px4's switches for its simulated sensors and EKF2's defaults for them.
SIH = {"SENS_EN_GPSSIM": 1.0, "SENS_EN_BAROSIM": 1.0}
EKF2_DEFAULTS = {"EKF2_GPS_DELAY": 0.0, "EKF2_NOAID_NOISE": 10.0, "EKF2_BARO_DELAY": 0.0}


def test_sih_is_told_its_gnss_height_noise_and_that_its_sensors_have_no_lag():
    needs = px4_sensor_needs(reader(SIH))
    assert [(n.name, n.relation, n.value) for n in needs] == [
        ("EKF2_GPS_DELAY", EQUALS, 0.0), ("EKF2_NOAID_NOISE", AT_MOST, 0.5), ("EKF2_BARO_DELAY", EQUALS, 0.0)]
    assert all(n.advisory for n in needs)  # they describe sensors: reported, never refused
    assert "1.78 m it reports" in needs[1].why


def test_only_the_gnss_height_noise_is_written_on_a_fresh_sih():
    needs = px4_sensor_needs(reader(SIH))
    assert [(n.name, v) for n, v in unmet(needs, EKF2_DEFAULTS)] == [("EKF2_NOAID_NOISE", 10.0)]
    assert unmet(needs, {**EKF2_DEFAULTS, "EKF2_NOAID_NOISE": 0.5}) == []  # the user's own 0.5 or less: kept
    assert [n.name for n, _ in unmet(needs, {**EKF2_DEFAULTS, "EKF2_NOAID_NOISE": 0.5, "EKF2_GPS_DELAY": 110.0})] \
        == ["EKF2_GPS_DELAY"]  # PX4's default for real receivers, wrong for SIH's


def test_a_simulated_barometer_alone_is_only_checked_for_its_lag():
    needs = px4_sensor_needs(reader({"SENS_EN_GPSSIM": 0.0, "SENS_EN_BAROSIM": 1.0}))
    assert [n.name for n in needs] == ["EKF2_BARO_DELAY"]


def test_a_vehicle_with_real_sensors_is_asked_nothing():
    read = reader({})  # a PX4 build without the simulated sensors has neither switch
    assert px4_sensor_needs(read) == []
    assert read.asked == ["SENS_EN_GPSSIM", "SENS_EN_BAROSIM"]
    assert px4_sensor_needs(reader({"SENS_EN_GPSSIM": 0.0, "SENS_EN_BAROSIM": 0.0})) == []


def test_the_px4_profile_uses_the_table():
    assert PX4.sensor_table is px4_sensor_needs
