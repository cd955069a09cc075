"""fly --reanchor: the setpoint re-anchored to the vehicle's measured state before the closure.

The anchors' correction is checked against quintics solved here from their six boundary
conditions (a linear system, not the closed-form basis the code uses), and the setpoints a
Flight streams are checked at the anchor instants against the measured state fed to it as
LOCAL_POSITION_NED, from the blend's end on against the plan, and in between for continuity
of position, velocity and acceleration (finite differences of the streamed setpoints)."""
from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import aerograsp
from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.flight.corrections.reanchoring import MIN_BLEND, ReanchorSchedule, Reanchoring
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]
WINDOW = (4.0, 4.5)


def quintic(t0: float, t1: float, p0: np.ndarray, v0: np.ndarray):
    """The per-axis quintic with value p0, slope v0, curvature 0 at t0 and zero value, slope
    and curvature at t1: coefficients solved from the 6x6 system, evaluated as (d, d', d'')."""
    def rows(t):
        return [[t ** k for k in range(6)], [k * t ** (k - 1) if k else 0.0 for k in range(6)],
                [k * (k - 1) * t ** (k - 2) if k > 1 else 0.0 for k in range(6)]]
    a = np.array(rows(0.0) + rows(t1 - t0))
    coeffs = np.linalg.solve(a, np.vstack([p0, v0, np.zeros(3), np.zeros((3, 3))]))

    def at(t):
        if not t0 <= t < t1:
            return np.zeros(3), np.zeros(3), np.zeros(3)
        r = np.array(rows(t - t0))
        return r[0] @ coeffs, r[1] @ coeffs, r[2] @ coeffs
    return at


def base(t: float):
    """A stand-in for the streamed setpoint before the anchors: a smooth curve (W, m)."""
    return (np.array([math.sin(t), 0.3 * t ** 2, 1.0 - 0.1 * t]), np.array([math.cos(t), 0.6 * t, -0.1]))


def measured(t: float):
    """The vehicle: off the setpoint by an error that moves (0.1 m, 0.2 m/s scale)."""
    p, v = base(t)
    return p + np.array([0.05, -0.1 + 0.1 * t - 0.3, 0.04]), v + np.array([0.0, 0.1, -0.05 * math.cos(t)])


def fly_anchors(schedule: ReanchorSchedule):
    """Feed a Reanchoring the offsets of ``measured`` from ``base`` plus its own correction every
    20 ms, as the flight does; returns it and the anchor instants taken."""
    r = Reanchoring(schedule, WINDOW, 0.0)
    said = []
    for t in np.arange(2.0, 4.6, 0.02):
        sent_p, sent_v = base(t)
        d, dd, _ = r.at(t)
        p, v = measured(t)
        r.observe(float(t), p - (sent_p + d), v - (sent_v + dd), said.append)
    return r, said


def test_one_anchor_is_the_measured_offset_fading_out_by_the_closure():
    r, said = fly_anchors(ReanchorSchedule.checked(0.8))
    (report,) = r.reports
    assert report["taken"] and len(said) == 1 and "re-anchored" in said[0]
    t_k = report["t"]
    assert WINDOW[0] - 0.8 <= t_k < WINDOW[0] - 0.8 + 0.02 + 1e-9
    p, v = measured(t_k)
    expect = quintic(t_k, WINDOW[0], p - base(t_k)[0], v - base(t_k)[1])
    for t in np.linspace(t_k, WINDOW[0] + 0.3, 60):
        for got, want in zip(r.at(t), expect(t)):
            np.testing.assert_allclose(got, want, atol=1e-9)


def test_several_anchors_put_the_setpoint_on_the_measured_state_each_time():
    # (a bound high enough for the last, 0.25 s blend: the next test is about the bound)
    r, _ = fly_anchors(ReanchorSchedule.checked(1.0, every=0.25, max_acceleration=20.0))
    taken = [a for a in r.reports if a["taken"]]
    assert len(taken) == len(r.reports) == 4  # 3.0, 3.25, 3.5, 3.75: 4.0 is the closure's start
    for a in taken:
        t = a["t"]
        d, dd, _ = r.at(t)
        p, v = measured(t)
        np.testing.assert_allclose(base(t)[0] + d, p, atol=1e-9)
        np.testing.assert_allclose(base(t)[1] + dd, v, atol=1e-9)
    # the acceleration added is continuous across each anchor (each new quintic starts at d'' = 0)
    for a in taken[1:]:
        before, after = r.at(a["t"] - 1e-7)[2], r.at(a["t"])[2]
        np.testing.assert_allclose(before, after, atol=1e-4)


def test_position_only_keeps_the_streamed_velocity_and_the_middle_blend_ends_later():
    r, _ = fly_anchors(ReanchorSchedule.checked(0.8, blend_end="closure-middle", velocity=False))
    (a,) = r.reports
    assert r.t_end == pytest.approx(0.5 * sum(WINDOW))
    d, dd, _ = r.at(a["t"])
    np.testing.assert_allclose(base(a["t"])[0] + d, measured(a["t"])[0], atol=1e-9)
    np.testing.assert_allclose(dd, 0.0, atol=1e-12)
    assert np.linalg.norm(r.at(WINDOW[0] + 0.1)[0]) > 1e-4  # still fading inside the closure
    for part in r.at(r.t_end):
        np.testing.assert_array_equal(part, 0.0)


def test_an_anchor_that_would_exceed_the_acceleration_bound_is_not_taken():
    # 0.1 m and 0.2 m/s over 0.8 s need about 1 m/s^2; the bound 0.2 refuses it
    r, said = fly_anchors(ReanchorSchedule.checked(0.8, max_acceleration=0.2))
    (a,) = r.reports
    assert not a["taken"] and "--reanchor-max-acceleration" in a["reason"] and "not re-anchored" in said[0]
    # the peak reported is the independent quintic's, sampled densely
    p, v = measured(a["t"])
    expect = quintic(a["t"], WINDOW[0], p - base(a["t"])[0], v - base(a["t"])[1])
    peak = max(np.linalg.norm(expect(t)[2]) for t in np.linspace(a["t"], WINDOW[0], 4001)[:-1])
    assert a["peak_acceleration_m_s2"] == pytest.approx(peak, rel=2e-3)
    assert 0.2 < peak
    for part in r.at(3.6):
        np.testing.assert_array_equal(part, 0.0)


def test_the_bound_holds_for_every_anchor_taken():
    r, _ = fly_anchors(ReanchorSchedule.checked(1.2, every=0.1, max_acceleration=1.5))
    assert any(a["taken"] for a in r.reports)
    for t in np.linspace(2.8, WINDOW[0], 2000):
        assert np.linalg.norm(r.at(t)[2]) <= 1.5 * (1 + 1e-2)


def test_a_non_finite_measurement_is_reported_and_never_reaches_the_setpoint():
    r = Reanchoring(ReanchorSchedule.checked(0.5), WINDOW, 0.0)
    said = []
    r.observe(3.5, [np.nan, 0.0, 0.0], [0.0, 0.0, 0.0], said.append)
    assert r.reports[0]["taken"] is False and "non-finite" in r.reports[0]["reason"]
    assert all(np.all(np.isfinite(x)) for t in np.linspace(3.4, 4.6, 50) for x in r.at(t))


def test_anchors_passed_without_a_position_report_are_reported_not_taken_in_a_burst():
    r = Reanchoring(ReanchorSchedule.checked(1.0, every=0.25), WINDOW, 0.0)
    said = []
    r.observe(3.6, [0.05, 0.0, 0.0], [0.0, 0.0, 0.0], said.append)  # the first report after 3.0, 3.25 and 3.5
    assert [a["scheduled"] for a in r.reports] == [3.0, 3.25, 3.5]
    assert [a["taken"] for a in r.reports] == [False, False, True] and len(said) == 3
    np.testing.assert_allclose(r.at(3.6)[0], [0.05, 0.0, 0.0], atol=1e-12)  # one anchor's offset, not three


@pytest.mark.parametrize("kwargs, field", [
    ({"before": 0.0}, "--reanchor"), ({"before": math.nan}, "--reanchor"), ({"before": 11.0}, "--reanchor"),
    ({"before": 0.5, "every": 0.01}, "--reanchor-every"), ({"before": 0.5, "every": -1.0}, "--reanchor-every"),
    ({"before": 0.5, "blend_end": "closure-end"}, "--reanchor-until"),
    ({"before": 0.5, "max_acceleration": 0.0}, "--reanchor-max-acceleration"),
    ({"before": 0.5, "max_acceleration": math.inf}, "--reanchor-max-acceleration"),
])
def test_bad_schedules_are_typed_errors(kwargs, field):
    with pytest.raises(aerograsp.InvalidParameterError) as info:
        ReanchorSchedule.checked(**kwargs)
    assert info.value.field == field


@pytest.mark.parametrize("before", [4.0, 0.1])
def test_an_anchor_outside_the_transfer_in_is_refused(before):
    # 4.0 s before a closure at 4.0 s is the plan's start; 0.1 s leaves less than MIN_BLEND
    assert 0.1 < MIN_BLEND
    with pytest.raises(aerograsp.InvalidParameterError) as info:
        Reanchoring(ReanchorSchedule.checked(before), WINDOW, 0.0)
    assert info.value.field == "--reanchor"


# --- the setpoints a Flight streams -------------------------------------------------------------

@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("reanchor") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return load_plan_dir(out)


class _Link:
    """What Flight touches of a VehicleLink here: its profile, the message hook, no attitude."""

    def __init__(self, profile) -> None:
        self.profile = profile
        self.on_message = None
        self.state = SimpleNamespace(attitude=None)


def test_the_streamed_setpoint_starts_at_the_measured_state_and_returns_to_the_plan(plan):
    from aerograsp.mavlink.autopilot.profiles import PROFILES
    from aerograsp.mavlink.flight.progress import FlightProgress
    from aerograsp.mavlink.flight.sequence import Flight, FlyConfig
    from aerograsp.mavlink.transport.dialect import mavlink
    from aerograsp.mavlink.transport.frames import position_ned_to_w, position_w_to_ned, vector_ned_to_w, vector_w_to_ned

    traj = PlanTrajectory(plan)
    window = traj.grasp_window()
    schedule = ReanchorSchedule.checked(0.9, every=0.3, max_acceleration=10.0)  # anchors at -0.9, -0.6, -0.3 s
    config = FlyConfig(control="position", reanchor=schedule, accel_lead=0.0)
    flight = Flight(traj, config, _Link(PROFILES["px4"]), None, FlightProgress(quiet=True))
    flight.reanchoring = Reanchoring(schedule, window, traj.start_time)  # as stream_plan makes it
    t0 = 10.0  # stream time of the plan's start
    flight.plan_stream_start = t0
    seg = flight.begin("plan", flight.plan_point(t0), t0=t0)

    def sent(t_plan):
        sp = seg.point(t0 + t_plan - traj.start_time)[0]
        return (position_ned_to_w(sp.position, config.origin), vector_ned_to_w(sp.velocity),
                vector_ned_to_w(sp.acceleration))

    def vehicle(t_plan):  # the plan, 0.12 m behind along its motion and 3 cm high, 0.15 m/s slow
        w = traj.world(np.array([t_plan]))
        return w.position[0] + np.array([0.0, -0.12, 0.03]), w.velocity[0] * 0.85

    fed = {}
    for t_plan in np.arange(window[0] - 1.2, window[1], 0.02):
        p, v = vehicle(t_plan)
        n, vn = position_w_to_ned(p, config.origin), vector_w_to_ned(v)
        stamp = int(round((t0 + t_plan - traj.start_time) * 1000))
        fed[stamp] = (p, v)
        flight._on_message(mavlink.MAVLink_local_position_ned_message(stamp, *n, *vn))
    taken = [a for a in flight.reanchoring.reports if a["taken"]]
    assert len(taken) == len(flight.reanchoring.reports) == 3
    for a in taken:  # at each anchor instant the streamed setpoint is the measured state
        p, v = fed[int(round((t0 + a["t"] - traj.start_time) * 1000))]
        sp, sv, _ = sent(a["t"])
        np.testing.assert_allclose(sp, p, atol=1e-5)
        np.testing.assert_allclose(sv, v, atol=1e-5)
    for t in np.linspace(window[0], window[1], 20):  # from the blend's end on: the plan's own setpoint
        w = traj.world(np.array([t]))
        sp, sv, _ = sent(t)
        np.testing.assert_allclose(sp, w.position[0], atol=1e-5)
        np.testing.assert_allclose(sv, w.velocity[0], atol=1e-5)
    h = 1e-4  # C2 in between: the setpoints' derivatives are their own velocity and acceleration
    edges = [a["t"] for a in taken] + [window[0]]
    for lo, hi in zip(edges[:-1], edges[1:]):
        for t in np.linspace(lo + 0.01, hi - 0.01, 9):
            (pm, vm, _), (pp, vp, _), (_, v, a) = sent(t - h), sent(t + h), sent(t)
            np.testing.assert_allclose((pp - pm) / (2 * h), v, atol=2e-4)
            np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=5e-3)
    for a in taken:  # and the acceleration does not jump at an anchor
        np.testing.assert_allclose(sent(a["t"] - 1e-3)[2], sent(a["t"])[2], atol=0.05)


# --- a flight on the test vehicle (protocol only: accuracy is measured on PX4 SITL) --------------

def test_a_flight_with_reanchoring_reports_its_anchors(tmp_path):
    import json
    import socket
    import subprocess
    import sys

    plan_dir = tmp_path / "paper_a"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_robust.yaml"), "-o", str(plan_dir), "-q"]) == 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    run = [sys.executable, "-m", "aerograsp.cli"]
    with open(tmp_path / "sitl.log", "w") as log:
        vehicle = subprocess.Popen(run + ["sitl", "--listen", f"udpin:127.0.0.1:{port}", "--speedup", "2",
                                          "--duration", "600", "--flavour", "px4"], stdout=log, stderr=subprocess.STDOUT)
        try:  # settle as tightly as on ArduPilot and no --accel-lead: the test vehicle has no lag (test_mavlink_fly.py)
            done = subprocess.run(run + ["fly", str(plan_dir), "--connect", f"udpout:127.0.0.1:{port}",
                                         "--autopilot", "px4", "--speedup", "2", "--approach-speed", "2",
                                         "--settle-time", "0.5", "--hold-time", "1", "--heartbeat-timeout", "10",
                                         "--configure-autopilot", "--settle-tolerance", "0.1", "--settle-speed", "0.1",
                                         "--accel-lead", "0", "--reanchor", "0.7", "--reanchor-every", "0.2",
                                         # PX4's default closure loop off: at its gains the test vehicle, at its
                                         # rotor limits in this plan's dive, is pushed off the plan and no anchor
                                         # stays under the bound (docs/flying-px4.md section 17); this test is
                                         # about the anchors' report
                                         "--closure-loop", "off",
                                         "-o", str(tmp_path / "out")], capture_output=True, text=True, timeout=150)
        finally:
            vehicle.terminate()
            vehicle.wait(timeout=10)
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "flight.json").read_text())
    anchors = summary["reanchoring"]["anchors"]
    window = PlanTrajectory(load_plan_dir(plan_dir)).grasp_window()
    assert [round(a["scheduled"] - window[0], 6) for a in anchors] == [-0.7, -0.5, -0.3]
    for a in anchors:  # each measured at the first position report on or after its time, and said
        assert a["scheduled"] <= a["t"] < a["scheduled"] + 0.1
        assert all(math.isfinite(x) for x in a["offset_m"] + a["velocity_offset_m_s"])
        if a["taken"]:
            assert a["peak_acceleration_m_s2"] <= 3.0
    assert any(a["taken"] for a in anchors)
    assert sum("re-anchored" in line for line in done.stderr.splitlines()) == len(anchors)


@pytest.mark.parametrize("extra, field", [
    (["--reanchor", "soon"], "--reanchor"),
    (["--reanchor", "0"], "--reanchor"),
    (["--reanchor", "6"], "--reanchor"),  # before the plan's start: the closure is at 4.19 s
    (["--reanchor-every", "0.25"], "--reanchor-every"),  # without --reanchor
    (["--reanchor", "off", "--reanchor-max-acceleration", "2"], "--reanchor-max-acceleration"),
    (["--reanchor", "0.6", "--lead", "0.1"], "--reanchor"),
    (["--reanchor", "0.6", "--control", "attitude"], "--reanchor"),
    (["--reanchor", "0.6", "--reanchor-every", "0.01"], "--reanchor-every"),
    (["--reanchor", "0.6", "--reanchor-max-acceleration", "nan"], "--reanchor-max-acceleration"),
])
def test_bad_options_are_refused_by_name_before_anything_is_sent(tmp_path, capsys, extra, field):
    plan_dir = tmp_path / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(plan_dir), "-q"]) == 0
    capsys.readouterr()
    assert cli.main(["fly", str(plan_dir), "--autopilot", "px4", "--dry-run", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {field}:"), err


def test_the_default_is_off_and_a_dry_run_names_it_when_asked(tmp_path):
    import subprocess
    import sys

    plan_dir = tmp_path / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(plan_dir), "-q"]) == 0
    fly = [sys.executable, "-m", "aerograsp.cli", "fly", str(plan_dir), "--autopilot", "px4", "--dry-run"]
    default = subprocess.run(fly, capture_output=True, text=True, timeout=60)
    asked = subprocess.run(fly + ["--reanchor", "0.6"], capture_output=True, text=True, timeout=60)
    assert default.returncode == asked.returncode == 0, (default.stderr, asked.stderr)
    assert "--reanchor" not in default.stdout
    assert "0.6 s before the closure (--reanchor)" in asked.stdout
