"""What each autopilot's sensor table (``fly --configure-autopilot``) tells its estimator.

ArduPilot: the EKF's sensor lags and noise on an ArduPilot SITL. The expected values are written
out from the SITL's own parameters (SIM_GPS1_LAG_MS 100 ms, SIM_BARO_DELAY 0 ms,
SIM_GPS1_VERR_X/Y 0, SIM_GPS1_ACC 0.3 m, SIM_BARO_RND 0 on ../shared/sitl/ardupilot) plus the
15 ms a fix takes on top of that to reach the EKF (measured, docs/flying-ardupilot.md) and EKF3's
noise floors (0.05 m/s, 0.1 m: it constrains EK3_VELNE_M_NSE and EK3_ALT_M_NSE to them), not
recomputed with the table's code.

PX4: EKF2 told the lag of SIH's simulated sensors. SIH's simulated receiver and barometer stamp
each sample with the simulator's own time (PX4's ``sensor_gps_sim``, ``sensor_baro_sim``;
measured in docs/flying-px4.md, section 13), so the lag EKF2 is told for each is 0, written out
here, not recomputed with the table's code. Their noise is deliberately not told (told, the
estimate got worse: the same page).
"""
from __future__ import annotations

import pytest

from aerograsp.mavlink.autopilot.ardupilot import ardupilot_sensor_needs
from aerograsp.mavlink.autopilot.parameters import AT_MOST, EQUALS, ParameterNeed, unmet
from aerograsp.mavlink.autopilot.profiles import ARDUPILOT, PX4
from aerograsp.mavlink.autopilot.px4 import px4_sensor_needs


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


#: ../shared/sitl/ardupilot's simulated sensors (what its parameters report).
SITL = {"SIM_GPS1_LAG_MS": 100.0, "SIM_BARO_DELAY": 0.0, "SIM_GPS1_VERR_X": 0.0, "SIM_GPS1_VERR_Y": 0.0,
        "SIM_GPS1_ACC": 0.3, "SIM_BARO_RND": 0.0}


def test_a_sitl_is_told_its_noise_free_sensors_down_to_ekf3s_floors():
    needs = ardupilot_sensor_needs(reader(SITL))
    assert [(n.name, n.relation, n.value) for n in needs] == [
        ("GPS1_DELAY_MS", EQUALS, 115.0), ("EK3_HGT_DELAY", EQUALS, 0.0), ("EK3_VELNE_M_NSE", AT_MOST, 0.05),
        ("EK3_POSNE_M_NSE", AT_MOST, 0.3), ("EK3_ALT_M_NSE", AT_MOST, 0.1)]
    assert all(n.advisory for n in needs)
    assert "SIM_GPS1_VERR 0" in needs[2].why and "floor 0.05" in needs[2].why
    assert "SIM_GPS1_ACC 0.3" in needs[3].why and "floor" not in needs[3].why


def test_a_noisier_simulated_gps_is_told_as_simulated():
    needs = ardupilot_sensor_needs(reader({**SITL, "SIM_GPS1_VERR_X": 0.3, "SIM_GPS1_VERR_Y": 0.4,
                                           "SIM_BARO_RND": 0.5}))
    told = {n.name: n.value for n in needs}
    assert told["EK3_VELNE_M_NSE"] == pytest.approx(0.5) and told["EK3_ALT_M_NSE"] == 0.5
    assert ParameterNeed("EK3_VELNE_M_NSE", AT_MOST, 0.05, "").met_by(0.05)
    assert not ParameterNeed("EK3_VELNE_M_NSE", AT_MOST, 0.05, "").met_by(0.3)


def test_older_sitl_builds_name_the_gps_lag_without_the_instance_number():
    needs = ardupilot_sensor_needs(reader({"SIM_GPS_LAG_MS": 200.0, "SIM_BARO_DELAY": 30.0, "SIM_GPS_ACC": 0.5}))
    assert [(n.name, n.value) for n in needs] == [("GPS_DELAY_MS", 215.0),
                                                 ("EK3_HGT_DELAY", 30.0), ("EK3_POSNE_M_NSE", 0.5)]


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


def test_the_ardupilot_profile_uses_the_table():
    assert ARDUPILOT.sensor_table is ardupilot_sensor_needs


# --- PX4 SIH ---------------------------------------------------------------------------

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
