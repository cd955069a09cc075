"""The external position source of ``aerograsp fly --external-position`` (a motion-capture stand-in).

Checked against independent constructions: the ODOMETRY a fix becomes (frames, the body-frame
velocity from a rotation built by hand, the covariance, the vertical datum), the stand-in's
mapping of the simulator's truth and its noise statistics, the PX4 parameter table, the
bytewise encoding of PX4's integer parameters, the drag law fed forward for SIH, and the CLI's
refusal of bad options (exit 2, before any connection).
"""
from __future__ import annotations

import math
import struct
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.mavlink.autopilot.parameters import AT_MOST, EQUALS, ParameterNeed, unmet
from aerograsp.mavlink.autopilot.px4 import external_position_boot_needs, external_position_needs
from aerograsp.mavlink.flight.corrections.drag import PX4_SIH_DRAG, DragModel
from aerograsp.mavlink.flight.external_position import ExternalFix, SitlTruthSource, odometry_message
from aerograsp.mavlink.flight.truth import LocalTruth
from aerograsp.mavlink.transport.dialect import mavlink
from aerograsp.mavlink.transport.link import float_as_int32, int32_as_float

ROOT = Path(__file__).resolve().parents[3]
LAT0, LON0, ALT0_MM = 473977452, 85455943, 488944  # a GPS_GLOBAL_ORIGIN of the SIH SITL


def hil_state(lat: int, lon: int, alt_mm: int, v_cm=(0, 0, 0), q=(1.0, 0.0, 0.0, 0.0)) -> SimpleNamespace:
    """A stand-in HIL_STATE_QUATERNION with the fields the source reads."""
    return SimpleNamespace(get_type=lambda: "HIL_STATE_QUATERNION", lat=lat, lon=lon, alt=alt_mm,
                           vx=v_cm[0], vy=v_cm[1], vz=v_cm[2], attitude_quaternion=list(q),
                           rollspeed=0.0, pitchspeed=0.0, yawspeed=0.0)


def test_a_fix_becomes_odometry_in_local_ned_with_the_velocity_in_the_body_frame():
    # heading east (yaw +90 deg about NED's down axis): q = (cos 45, 0, 0, sin 45)
    q = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))
    fix = ExternalFix(np.array([1.0, 2.0, -3.0]), np.array([1.0, 0.0, 0.5]), q)
    msg = odometry_message(fix, 123456, noise=0.02, down_offset=-488.944)
    assert msg.frame_id == mavlink.MAV_FRAME_LOCAL_NED and msg.child_frame_id == mavlink.MAV_FRAME_BODY_FRD
    # PX4 hands MOCAP-typed odometry to a topic EKF2 does not read: VISION
    assert msg.estimator_type == mavlink.MAV_ESTIMATOR_TYPE_VISION
    assert (msg.x, msg.y) == (1.0, 2.0) and msg.z == pytest.approx(-3.0 - 488.944)
    # facing east, north is to the vehicle's left (-y in FRD), down stays down
    assert (msg.vx, msg.vy, msg.vz) == pytest.approx((0.0, -1.0, 0.5), abs=1e-12)
    assert msg.pose_covariance[0] == msg.pose_covariance[6] == msg.pose_covariance[11] == pytest.approx(0.02 ** 2)
    assert all(math.isnan(c) for i, c in enumerate(msg.pose_covariance) if i not in (0, 6, 11))
    assert msg.time_usec == 123456


def test_a_fix_with_a_nan_never_reaches_the_wire():
    fix = ExternalFix(np.array([0.0, math.nan, 0.0]), np.zeros(3), (1.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        odometry_message(fix, 0, noise=0.005)


def test_sitl_truth_maps_the_simulators_truth_with_the_estimators_origin():
    truth = LocalTruth()
    source = SitlTruthSource(truth, noise=0.0)
    assert source.on_message(hil_state(LAT0 + 1000, LON0, ALT0_MM)) is None  # no origin yet
    truth.set_origin(LAT0, LON0, ALT0_MM)
    fix = source.on_message(hil_state(LAT0 + 1000, LON0 + 2000, ALT0_MM + 3000, v_cm=(100, -50, 20)))
    # 1e-7 deg of latitude is 11.13 mm (R = 6378.137 km / 1e7 * pi / 180), longitude times cos(lat)
    north = 1000 * 6378137.0 * math.pi / 180 * 1e-7
    east = 2000 * 6378137.0 * math.pi / 180 * 1e-7 * math.cos(math.radians(LAT0 * 1e-7))
    np.testing.assert_allclose(fix.position_ned, [north, east, -3.0], atol=2e-4)
    np.testing.assert_allclose(fix.velocity_ned, [1.0, -0.5, 0.2])
    other = SimpleNamespace(get_type=lambda: "ATTITUDE")
    assert source.on_message(other) is None


def test_sitl_truth_adds_white_noise_of_the_declared_size():
    truth = LocalTruth()
    truth.set_origin(LAT0, LON0, ALT0_MM)
    source = SitlTruthSource(truth, noise=0.01, seed=7)
    clean = SitlTruthSource(truth, noise=0.0).on_message(hil_state(LAT0, LON0, ALT0_MM)).position_ned
    samples = np.array([source.on_message(hil_state(LAT0, LON0, ALT0_MM)).position_ned - clean for _ in range(4000)])
    assert np.all(np.abs(samples.mean(axis=0)) < 0.001)
    np.testing.assert_allclose(samples.std(axis=0), 0.01, rtol=0.05)
    lag1 = [np.corrcoef(samples[:-1, i], samples[1:, i])[0, 1] for i in range(3)]
    assert np.all(np.abs(lag1) < 0.06)  # white: successive fixes uncorrelated


def test_the_px4_table_makes_ekf2_fuse_the_source_instead_of_gnss():
    needs = {n.name: n for n in external_position_needs(noise=0.005, delay=0.015)}
    defaults = {"EKF2_EV_CTRL": 0, "EKF2_HGT_REF": 1, "EKF2_GPS_CTRL": 7, "EKF2_EVP_NOISE": 0.1}
    targets = {name: needs[name].target(value) for name, value in defaults.items()}
    assert targets == {"EKF2_EV_CTRL": 3, "EKF2_HGT_REF": 3, "EKF2_GPS_CTRL": 0, "EKF2_EVP_NOISE": 0.01}
    assert not unmet(needs.values(), targets)  # what is written meets every need
    # vision fusion is switched on last (GNSS off and the height reference moved first), so
    # EKF2 never starts it as a relative position beside GNSS; restored in the reverse order
    order = [n.name for n in external_position_needs(noise=0.005, delay=0.015)]
    assert order[-1] == "EKF2_EV_CTRL" and order.index("EKF2_GPS_CTRL") < order.index("EKF2_HGT_REF")
    # read at boot only: checked, never written; PX4's default horizon (200 ms) is flagged
    boot = external_position_boot_needs(0.015)
    flagged = {n.name for n, _ in unmet(boot, {"EKF2_DELAY_MAX": 200.0, "EKF2_EV_DELAY": 0.0})}
    assert flagged == {"EKF2_DELAY_MAX", "EKF2_EV_DELAY"}
    assert not unmet(boot, {"EKF2_DELAY_MAX": 100.0, "EKF2_EV_DELAY": 15.0})


def test_a_velocity_noise_offers_the_velocity_to_ekf2():
    # --external-velocity-noise: the fix's velocity carries its covariance, and EKF2 is told to
    # fuse it (EKF2_EV_CTRL bit 2) with that noise floor, still switched on last
    fix = ExternalFix(np.array([1.0, 2.0, -3.0]), np.array([1.0, 0.0, 0.5]), (1.0, 0.0, 0.0, 0.0))
    msg = odometry_message(fix, 0, noise=0.005, velocity_noise=0.03)
    assert msg.velocity_covariance[0] == msg.velocity_covariance[6] == msg.velocity_covariance[11] == pytest.approx(9e-4)
    assert all(math.isnan(c) for i, c in enumerate(msg.velocity_covariance) if i not in (0, 6, 11))
    assert all(math.isnan(c) for c in odometry_message(fix, 0, noise=0.005).velocity_covariance)
    listed = external_position_needs(noise=0.005, delay=0.015, velocity_noise=0.03)
    needs = {n.name: n for n in listed}
    assert needs["EKF2_EV_CTRL"].target(0) == 0b111 and needs["EKF2_EVV_NOISE"].target(0.1) == pytest.approx(0.03)
    assert listed[-1].name == "EKF2_EV_CTRL"
    truth = LocalTruth()
    truth.set_origin(LAT0, LON0, ALT0_MM)
    noisy = SitlTruthSource(truth, noise=0.0, seed=3, velocity_noise=0.03)
    v = np.array([noisy.on_message(hil_state(LAT0, LON0, ALT0_MM)).velocity_ned for _ in range(4000)])
    np.testing.assert_allclose(v.std(axis=0), 0.03, rtol=0.05)


def test_an_equal_need_is_met_only_by_its_value():
    need = ParameterNeed("EKF2_HGT_REF", EQUALS, 3, "test")
    assert need.met_by(3.0) and not need.met_by(1.0) and not need.met_by(4.0)
    assert need.target(1.0) == 3.0 and need.configurable()
    assert ParameterNeed("EKF2_GPS_CTRL", AT_MOST, 0, "test").target(7.0) == 0.0


@pytest.mark.parametrize("value", [0, 1, 3, 7, 15, -1, 2 ** 31 - 1, -(2 ** 31)])
def test_px4_integer_parameters_travel_as_their_own_bytes(value):
    as_float = int32_as_float(value)
    assert struct.pack("<f", as_float) == struct.pack("<i", value)
    assert float_as_int32(as_float) == value


def test_sih_drag_is_linear_whatever_the_thrust():
    v = np.array([3.0, -1.0, 0.5])
    tilted = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(0.6), -math.sin(0.6)], [0.0, math.sin(0.6), math.cos(0.6)]])
    for ratio in (0.5, 1.0, 2.0):
        np.testing.assert_allclose(PX4_SIH_DRAG.force(v, tilted, ratio), -1.0 * v, atol=1e-12)
    # the rotor-drag law (ArduPilot's SITL) grows with sqrt(thrust): 4 times the thrust, twice the drag
    rotor = DragModel(linear=1.0)
    np.testing.assert_allclose(rotor.force(v, tilted, 4.0), 2.0 * rotor.force(v, tilted, 1.0), atol=1e-12)


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ext") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return out


@pytest.mark.parametrize("extra, field", [
    (["--autopilot", "ardupilot", "--external-position", "sitl-truth"], "--external-position"),
    (["--autopilot", "px4", "--external-position", "sitl-truth", "--external-position-noise", "-0.1"],
     "--external-position-noise"),
    (["--autopilot", "px4", "--external-position", "sitl-truth", "--external-position-delay", "nan"],
     "--external-position-delay"),
    (["--autopilot", "px4", "--accel-lead", "0.9"], "--accel-lead"),
    (["--autopilot", "px4", "--external-position", "sitl-truth", "--external-velocity-noise", "-1"],
     "--external-velocity-noise"),
    (["--autopilot", "px4", "--rate", "1e9"], "--rate"),               # a resampled plan beyond memory
    (["--autopilot", "px4", "--telemetry-rate", "5000"], "--telemetry-rate"),
])
def test_bad_fly_options_are_bad_input(plan_dir, extra, field):
    done = subprocess.run([sys.executable, "-m", "aerograsp.cli", "fly", str(plan_dir), "--dry-run", *extra],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and field in lines[0], done.stderr


@pytest.mark.parametrize("extra, named, not_named", [
    (["--autopilot", "px4"], ["--accel-lead", "drag fed forward (1 N/(m/s) linear", "--drag-tilt"], []),
    (["--autopilot", "px4", "--accel-lead", "0", "--drag", "0,0", "--drag-tilt", "off"], [],
     ["--accel-lead", "drag fed forward", "--drag-tilt"]),
    (["--autopilot", "px4", "--drag-tilt", "off"], ["drag fed forward"], ["--drag-tilt"]),
])
def test_the_dry_run_names_what_is_added_to_the_plan(plan_dir, extra, named, not_named):
    # The dry run prints the plan's own setpoints; whatever fly adds to them in flight (for PX4
    # by default: the acceleration lead, SIH's drag fed forward, the drag-tilt shift) must be
    # named, and nothing that is switched off.
    done = subprocess.run([sys.executable, "-m", "aerograsp.cli", "fly", str(plan_dir), "--dry-run", *extra],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    stream = next(line for line in done.stdout.splitlines() if " setpoints over " in line)
    for text in named:
        assert text in stream, (text, stream)
    for text in not_named:
        assert text not in stream, (text, stream)
    assert "the plan's own setpoints" in done.stdout
