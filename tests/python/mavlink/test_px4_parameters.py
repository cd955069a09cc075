"""PX4's parameter table for the two control paths, and the tilt both paths must let through.

The estimator's noise (EKF2_ACC_NOISE, EKF2_GYR_NOISE) is about the estimate both paths close
their loops on, so it is asked for on both; the position controller's gains and velocity
limits only where PX4's position controller flies the plan. The thrust tilt with SIH's drag is
checked against the drag law written out here (SIH: -SIH_KDV v, linear, 1 N/(m/s) on 1 kg).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.autopilot.px4 import ESTIMATOR_NOISE, TRACKING_GAINS, px4_needs
from aerograsp.mavlink.flight.corrections.drag import PRESET_DRAG
from aerograsp.mavlink.flight.corrections.drag_tilt import peak_drag_tilt
from aerograsp.mavlink.setpoints.demands import plan_demands
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("px4") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return load_plan_dir(out)


@pytest.mark.parametrize("control", ["position", "attitude"])
def test_both_paths_ask_for_the_estimators_noise(plan, control):
    needs = {n.name: n for n in px4_needs(plan_demands(plan), control)}
    for name, value in ESTIMATOR_NOISE.items():
        assert needs[name].value == value
    assert "MC_ROLL_P" in needs and "MPC_TILTMAX_AIR" in needs


def test_only_the_position_path_asks_for_the_position_controllers_gains(plan):
    position = {n.name for n in px4_needs(plan_demands(plan), "position")}
    attitude = {n.name for n in px4_needs(plan_demands(plan), "attitude")}
    assert set(TRACKING_GAINS) <= position and not set(TRACKING_GAINS) & attitude
    assert "MPC_XY_VEL_MAX" in position and "MPC_XY_VEL_MAX" not in attitude


def test_the_thrust_tilt_with_sihs_drag_is_the_largest_tilt_of_a_plus_g_minus_kv(plan):
    traj = PlanTrajectory(plan)
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    drag = PRESET_DRAG["px4_sih_quadx"]
    times = np.arange(traj.start_time, traj.end_time, 0.005)
    w = traj.world(times)
    f = w.acceleration + np.array([0.0, 0.0, g]) + drag.linear * w.velocity / mass  # thrust / m, W
    expected = max(math.atan2(math.hypot(x, y), z) for x, y, z in f)
    got = peak_drag_tilt(traj, drag, mass, g)
    assert got == pytest.approx(expected, abs=math.radians(0.2))
    # the drag adds several degrees: a tilt limit from the plan's own tilt clips the transfers
    assert got > plan_demands(plan).tilt + math.radians(5.0)


class _Link:
    """What Flight's constructor touches of a VehicleLink: its profile and the message hook."""

    def __init__(self, profile) -> None:
        self.profile = profile
        self.on_message = None


@pytest.mark.parametrize("autopilot, control, with_drag", [
    ("px4", "attitude", True), ("px4", "position", True),
    ("ardupilot", "attitude", False), ("ardupilot", "position", True),
])
def test_which_paths_take_the_tilt_of_the_thrust_that_carries_the_drag(plan, autopilot, control, with_drag):
    from aerograsp.mavlink.autopilot.profiles import PROFILES
    from aerograsp.mavlink.flight.progress import FlightProgress
    from aerograsp.mavlink.flight.sequence import Flight, FlyConfig

    traj = PlanTrajectory(plan)
    config = FlyConfig(control=control, drag=PRESET_DRAG["px4_sih_quadx"])
    flight = Flight(traj, config, _Link(PROFILES[autopilot]), None, FlightProgress(quiet=True),
                    demands=plan_demands(plan))
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    expected = peak_drag_tilt(traj, config.drag, mass, g) if with_drag else plan_demands(plan).tilt
    assert flight.thrust_tilt() == pytest.approx(expected)


# --- the SIH airframe's rate gains (docs/flying-px4.md, section 16) ---------------------------

#: SIH airframe 10040's parameters as PX4 boots it (its defaults).
_SIH_DEFAULTS = {"SYS_AUTOSTART": 10040.0, "SIH_IXX": 0.025, "SIH_IYY": 0.025, "SIH_L_ROLL": 0.2,
                 "SIH_L_PITCH": 0.2, "SIH_T_MAX": 5.0, "SIH_T_TAU": 0.05}


def _reader(values):
    return lambda name: values.get(name)


def test_the_rate_gains_are_asked_of_the_sih_airframe_on_the_position_path_only():
    from aerograsp.mavlink.autopilot.parameters import EQUALS
    from aerograsp.mavlink.autopilot.px4 import SIH_RATE_GAINS, px4_airframe_needs

    needs = px4_airframe_needs(_reader(_SIH_DEFAULTS), "position")
    assert {n.name: n.value for n in needs} == SIH_RATE_GAINS
    assert all(n.relation == EQUALS for n in needs)
    assert set(SIH_RATE_GAINS) == {f"MC_{axis}RATE_{term}" for axis in ("ROLL", "PITCH") for term in "PID"}
    assert px4_airframe_needs(_reader(_SIH_DEFAULTS), "attitude") == []


@pytest.mark.parametrize("name, value", [
    ("SYS_AUTOSTART", 4001.0),   # a real quadrotor X airframe
    ("SYS_AUTOSTART", None),     # a vehicle that does not say
    ("SIH_IXX", 0.05),           # SIH with another inertia: its rate loop would differ
    ("SIH_T_TAU", 0.1),
    ("SIH_L_PITCH", None),
])
def test_any_other_vehicle_keeps_its_own_rate_tuning(name, value):
    from aerograsp.mavlink.autopilot.px4 import px4_airframe_needs

    params = dict(_SIH_DEFAULTS, **{name: value})
    assert px4_airframe_needs(_reader(params), "position") == []


def _attitude_loop_margin(rate_p, rate_i, rate_d, attitude_p, b=100.0, rotor_lag=0.04, delay=0.008):
    """Phase margin (deg) and resonance peak of PX4's roll attitude P loop around its rate PID
    (D on the measured rate) on the plant measured in PX4's log of SIH: angular acceleration
    ``b`` per unit of normalised torque behind a first-order rotor lag, plus ``delay`` for the
    gyro filter and the 250 Hz loop. Written out here from the block diagram, not from fly."""
    w = np.logspace(-1, 3, 40000)
    s = 1j * w
    plant = b / (s * (rotor_lag * s + 1.0)) * np.exp(-s * delay)
    rate_closed = plant * (rate_p + rate_i / s) / (1.0 + plant * (rate_p + rate_i / s + rate_d * s))
    open_loop = attitude_p / s * rate_closed
    crossing = int(np.argmin(np.abs(np.abs(open_loop) - 1.0)))
    return 180.0 + math.degrees(np.angle(open_loop[crossing])), float(np.max(np.abs(open_loop / (1.0 + open_loop))))


def test_the_sih_rate_gains_give_the_attitude_loop_its_phase_margin_back():
    from aerograsp.mavlink.autopilot.px4 import ATTITUDE_GAINS, SIH_RATE_GAINS

    k = ATTITUDE_GAINS["MC_ROLL_P"]
    # PX4's default rate gains (0.15, 0.2, 0.003) under MC_ROLL_P 10: ~35 deg and a ~1.8x peak
    # near 1.9 Hz, the wobble PX4's log shows
    margin, peak = _attitude_loop_margin(0.15, 0.2, 0.003, k)
    assert margin < 40.0 and peak > 1.5
    for axis in ("ROLL", "PITCH"):
        margin, peak = _attitude_loop_margin(SIH_RATE_GAINS[f"MC_{axis}RATE_P"], SIH_RATE_GAINS[f"MC_{axis}RATE_I"],
                                             SIH_RATE_GAINS[f"MC_{axis}RATE_D"], ATTITUDE_GAINS[f"MC_{axis}_P"])
        assert margin > 50.0 and peak < 1.2


class _SihParameters:
    """A parameter session on the SIH airframe: reads answer with its values (PX4's defaults for
    what the tables ask, 0 for the rest); nothing is written (check_parameters refuses first)."""

    def __init__(self) -> None:
        self.changed = []

    def read_optional(self, name):
        return _SIH_DEFAULTS.get(name)

    def read(self, names):
        return {name: {"MC_ROLLRATE_P": 0.15, "MC_PITCHRATE_P": 0.15}.get(name, 0.0) for name in names}


@pytest.mark.parametrize("flag", [False, True])
def test_the_rate_gains_are_asked_for_only_with_airframe_rate_gains(plan, flag):
    from aerograsp.mavlink.autopilot.profiles import PROFILES
    from aerograsp.mavlink.flight.progress import FlightProgress
    from aerograsp.mavlink.flight.sequence import Flight, FlyConfig

    config = FlyConfig(control="position", airframe_rate_gains=flag, configure_autopilot=False)
    flight = Flight(PlanTrajectory(plan), config, _Link(PROFILES["px4"]), None, FlightProgress(quiet=True),
                    demands=plan_demands(plan))
    flight.params = _SihParameters()
    with pytest.raises(Exception) as refused:  # the gains below the table's: refused before arming
        flight.check_parameters()
    asked = [n for n in flight.parameters["needs"] if "RATE_P ==" in n]
    assert (asked == ["MC_ROLLRATE_P == 0.4", "MC_PITCHRATE_P == 0.4"]) == flag and (not asked) == (not flag)
    assert ("MC_ROLLRATE_P" in str(refused.value)) == flag


def test_airframe_rate_gains_is_refused_on_ardupilot(plan, tmp_path, capsys):
    plan_dir = tmp_path / "plan"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(plan_dir), "-q"]) == 0
    assert cli.main(["fly", str(plan_dir), "--autopilot", "ardupilot", "--airframe-rate-gains", "--dry-run", "-q"]) == 2
    assert "--airframe-rate-gains" in capsys.readouterr().err
    assert cli.main(["fly", str(plan_dir), "--autopilot", "px4", "--airframe-rate-gains", "--dry-run", "-q"]) == 0


class _OtherAirframe(_SihParameters):
    """A PX4 vehicle that is not SIH airframe 10040 (a real quadrotor X)."""

    def read_optional(self, name):
        return {**_SIH_DEFAULTS, "SYS_AUTOSTART": 4001.0}.get(name)


def test_airframe_rate_gains_on_another_airframe_asks_nothing_and_says_so(plan):
    from aerograsp.mavlink.autopilot.profiles import PROFILES
    from aerograsp.mavlink.flight.progress import FlightProgress
    from aerograsp.mavlink.flight.sequence import Flight, FlyConfig

    notes = []
    progress = FlightProgress(quiet=True)
    progress.milestone = notes.append
    flight = Flight(PlanTrajectory(plan), FlyConfig(control="position", airframe_rate_gains=True),
                    _Link(PROFILES["px4"]), None, progress, demands=plan_demands(plan))
    flight.params = _OtherAirframe()
    with pytest.raises(Exception):  # the rest of the table is unmet on this stand-in: refused before arming
        flight.check_parameters()
    from aerograsp.mavlink.autopilot.px4 import SIH_RATE_GAINS

    assert not [n for n in flight.parameters["needs"] if n.split()[0] in SIH_RATE_GAINS]
    assert "not the airframe" in flight.parameters["airframe_rate_gains"]
    assert any("--airframe-rate-gains" in note for note in notes)


def test_airframe_rate_gains_is_refused_on_the_attitude_path(plan, tmp_path, capsys):
    plan_dir = tmp_path / "plan"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(plan_dir), "-q"]) == 0
    assert cli.main(["fly", str(plan_dir), "--autopilot", "px4", "--control", "attitude", "--airframe-rate-gains",
                     "--dry-run", "-q"]) == 2
    assert "--airframe-rate-gains: only with --control position" in capsys.readouterr().err
