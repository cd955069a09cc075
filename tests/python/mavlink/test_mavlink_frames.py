"""W <-> NED at the MAVLink boundary against hand-computed cases, the type_mask, the message
encoder, the Hermite resampler and the test vehicle's attitude report."""
from __future__ import annotations

import math

import numpy as np
import pytest

from aerograsp import _core
from aerograsp.mavlink.transport import frames as f
from aerograsp.mavlink.transport.dialect import mavlink, new_encoder
from aerograsp.mavlink.setpoints.resample import hermite, uniform_times

PI = math.pi


@pytest.mark.parametrize("p_w, p_ned", [
    ([1, 0, 0], [0, 1, 0]),     # 1 m east  -> 1 m east in NED (y)
    ([0, 1, 0], [1, 0, 0]),     # 1 m north -> x_ned
    ([0, 0, 1], [0, 0, -1]),    # 1 m up    -> 1 m negative down
    ([2, -3, 4], [-3, 2, -4]),
])
def test_position_north_east_down(p_w, p_ned):
    assert f.position_w_to_ned(p_w).tolist() == p_ned
    assert f.vector_w_to_ned(p_w).tolist() == p_ned  # velocity and acceleration: the same map
    assert f.position_ned_to_w(p_ned).tolist() == p_w


def test_local_origin_offset_shifts_positions_only():
    origin = f.LocalOrigin(north=10.0, east=-2.0, down=0.5)
    assert f.position_w_to_ned([1, 2, 3], origin).tolist() == [12.0, -1.0, -2.5]
    assert f.position_ned_to_w([12.0, -1.0, -2.5], origin).tolist() == [1.0, 2.0, 3.0]
    assert f.vector_w_to_ned([1, 2, 3]).tolist() == [2.0, 1.0, -3.0]
    assert f.LocalOrigin.parse("10, -2, 0.5") == origin
    with pytest.raises(_core.InvalidParameterError) as e:
        f.LocalOrigin.parse("1,2")
    assert e.value.field == "--origin-offset"


@pytest.mark.parametrize("psi, heading", [
    (0.0, PI / 2),            # facing east (x_W): NED heading 90 deg
    (PI / 2, 0.0),            # facing north: 0
    (PI, -PI / 2),            # facing west: -90 deg
    (-PI / 2, PI),            # facing south: +180 deg, wrapped to +pi, never -pi
    (-3 * PI / 4, -3 * PI / 4),  # south-west (paper example a)
    (PI / 4, PI / 4),         # north-east
    (2 * PI, PI / 2),         # an unwrapped yaw wraps back
])
def test_yaw(psi, heading):
    assert f.yaw_w_to_ned(psi) == pytest.approx(heading, abs=1e-12)
    assert f.wrap_pi(f.yaw_ned_to_w(heading) - psi) == pytest.approx(0.0, abs=1e-12)


def test_wrap_interval_is_open_at_minus_pi():
    assert f.wrap_pi(-PI) == PI
    assert f.wrap_pi(PI) == PI
    w = f.wrap_pi(np.linspace(-10, 10, 1001))
    assert np.all(w > -PI) and np.all(w <= PI)


def test_yaw_rate_flips_sign():
    assert f.yaw_rate_w_to_ned(0.3) == -0.3  # counter-clockwise seen from above = negative in NED
    assert f.yaw_rate_w_to_ned(np.array([1.0, -2.0])).tolist() == [-1.0, 2.0]


def test_type_mask_from_pymavlink_constants():
    m = mavlink
    used = [m.POSITION_TARGET_TYPEMASK_X_IGNORE, m.POSITION_TARGET_TYPEMASK_Y_IGNORE,
            m.POSITION_TARGET_TYPEMASK_Z_IGNORE, m.POSITION_TARGET_TYPEMASK_VX_IGNORE,
            m.POSITION_TARGET_TYPEMASK_VY_IGNORE, m.POSITION_TARGET_TYPEMASK_VZ_IGNORE,
            m.POSITION_TARGET_TYPEMASK_AX_IGNORE, m.POSITION_TARGET_TYPEMASK_AY_IGNORE,
            m.POSITION_TARGET_TYPEMASK_AZ_IGNORE, m.POSITION_TARGET_TYPEMASK_FORCE_SET]
    angle, rate = f.type_mask(f.YawMode.ANGLE), f.type_mask(f.YawMode.RATE)
    assert angle == m.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
    assert rate == m.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    for bit in used:
        assert not angle & bit and not rate & bit
    assert f.describe_type_mask(angle) == "0x0800 (YAW_RATE_IGNORE)"


def test_encoded_message_decodes_to_the_setpoint():
    enc = f.SetpointEncoder(target_system=7, target_component=1)
    sp = f.NedSetpoint((1.5, -2.25, -3.0), (0.1, 0.2, -0.3), (0.01, -0.02, 0.5), -2.356194490192345, 0.7)
    frame = enc.message(123456, sp).pack(new_encoder())
    msg = new_encoder().decode(bytearray(frame))
    assert msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED"
    assert (msg.time_boot_ms, msg.target_system, msg.target_component) == (123456, 7, 1)
    assert msg.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED
    assert msg.type_mask == mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
    want = np.float32(sp.values()[:10])
    got = np.float32([msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy, msg.afz, msg.yaw])
    assert np.array_equal(want, got)
    assert msg.yaw_rate == 0.0  # ignored in yaw mode, sent as 0


def test_yaw_and_rate_mode_carries_both_heading_fields():
    """--yaw-mode yaw+rate (PX4's default): nothing ignored, the yaw and its rate both on the wire."""
    enc = f.SetpointEncoder(yaw_mode=f.YawMode.BOTH)
    sp = f.NedSetpoint((1.0, 2.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -2.5, -0.6)
    msg = new_encoder().decode(bytearray(enc.message(40, sp).pack(new_encoder())))
    assert msg.type_mask == 0
    assert f.describe_type_mask(msg.type_mask) == "0x0000 (nothing ignored)"
    assert (np.float32(msg.yaw), np.float32(msg.yaw_rate)) == (np.float32(-2.5), np.float32(-0.6))


def test_the_yaw_mode_option_picks_the_mask_and_defaults_to_the_yaw_alone():
    import argparse

    from aerograsp.mavlink.options import add_setpoint_options, encoder_from

    parser = argparse.ArgumentParser()
    add_setpoint_options(parser)
    masks = {mode: encoder_from(parser.parse_args(["--yaw-mode", mode])).type_mask for mode in ("yaw", "yaw-rate", "yaw+rate")}
    assert masks == {"yaw": mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE,
                     "yaw-rate": mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE, "yaw+rate": 0}
    assert encoder_from(parser.parse_args([])).type_mask == masks["yaw"]


def test_encoder_refuses_non_finite_values_and_bad_ids():
    enc = f.SetpointEncoder()
    for i in range(11):
        values = [0.0] * 11
        values[i] = math.nan if i % 2 else math.inf
        sp = f.NedSetpoint(tuple(values[:3]), tuple(values[3:6]), tuple(values[6:9]), values[9], values[10])
        with pytest.raises(_core.InvalidParameterError, match="non-finite"):
            enc.message(0, sp)
    with pytest.raises(_core.InvalidParameterError) as e:
        f.SetpointEncoder(target_system=256)
    assert e.value.field == "--target-system"


def test_hermite_reproduces_polynomials_exactly():
    knots = np.array([0.0, 0.3, 0.35, 1.0, 1.7])
    c = [0.5, -1.0, 2.0, 0.7, -0.4, 0.25]  # a quintic
    poly = np.polynomial.Polynomial(c)
    t = np.linspace(-0.2, 1.9, 400)
    q = hermite(knots, [poly(knots), poly.deriv(1)(knots), poly.deriv(2)(knots)], t)
    assert np.max(np.abs(q - poly(np.clip(t, 0.0, 1.7)))) < 1e-12
    cubic = np.polynomial.Polynomial(c[:4])
    q = hermite(knots, [cubic(knots), cubic.deriv(1)(knots)], t)
    assert np.max(np.abs(q - cubic(np.clip(t, 0.0, 1.7)))) < 1e-12
    vec = hermite(knots, [np.column_stack([poly(knots)] * 3), np.column_stack([poly.deriv(1)(knots)] * 3),
                          np.column_stack([poly.deriv(2)(knots)] * 3)], t)
    assert vec.shape == (400, 3)


def test_uniform_times_end_exactly_at_the_end():
    t = uniform_times(0.0, 1.0, 3.0)
    assert t[0] == 0.0 and t[-1] == 1.0 and np.all(np.diff(t) > 0)
    assert len(uniform_times(0.0, 1.0, 4.0)) == 5


def test_test_vehicle_attitude_in_ned():
    from aerograsp.mavlink.testvehicle.copter_model import rotation_z
    from aerograsp.mavlink.testvehicle.sitl_endpoint import attitude_ned

    roll, pitch, yaw = attitude_ned(rotation_z(PI / 2))  # level, facing north
    assert (roll, pitch, yaw) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert attitude_ned(rotation_z(0.0))[2] == pytest.approx(PI / 2)  # facing east
    theta = 0.2  # nose up while facing north: rotate about the east axis (x_W)
    c, s = math.cos(theta), math.sin(theta)
    Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    roll, pitch, yaw = attitude_ned(Rx @ rotation_z(PI / 2))
    assert (roll, pitch, yaw) == pytest.approx((0.0, theta, 0.0), abs=1e-12)
    phi = 0.3  # right wing down while facing north: rotate about north (y_W) by +phi
    Ry = np.array([[math.cos(phi), 0, math.sin(phi)], [0, 1, 0], [-math.sin(phi), 0, math.cos(phi)]])
    roll, pitch, yaw = attitude_ned(Ry @ rotation_z(PI / 2))
    assert (roll, pitch, yaw) == pytest.approx((phi, 0.0, 0.0), abs=1e-12)
