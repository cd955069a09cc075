"""fly --closure-loop: the outer loop on the gripper's error (closure_loop.py). The law is
checked against hand-integrated ramps (the smoothstep's integral written out here), its bounds
and continuity by sampling, its reference against the planner's own gripper column
(trajectory.csv ``gripper_*``), and the CLI's refusals by exit code and the option named."""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.flight.corrections.closure_loop import HOLD, ClosureLoop, ClosureLoopSettings, plan_gripper
from aerograsp.mavlink.flight.grasp import grasp_reference
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]
WINDOW = (2.0, 2.5)
DT = 0.02  # s, LOCAL_POSITION_NED at 50 Hz


def loop_with(settings: ClosureLoopSettings) -> ClosureLoop:
    """A loop whose reference is the origin and whose gripper sits on the centre: e = p."""
    loop = ClosureLoop(settings.checked(), WINDOW, np.zeros(3))
    loop.reference = lambda t: np.zeros(3)
    return loop


def integral_of_weight(t: float, start: float, fade: float) -> float:
    """Integral of the gain's weight from ``start`` to ``t``: over the fade, of 3u^2 - 2u^3
    (fade (u^3 - u^4 / 2)), then 1 per second."""
    u = min(max((t - start) / fade, 0.0), 1.0)
    return fade * (u ** 3 - u ** 4 / 2.0) + max(t - start - fade, 0.0)


def fly(loop: ClosureLoop, error_of_t, t_end: float, dt: float = DT):
    """Feed the loop ``error_of_t(t)`` every ``dt`` s; returns the times."""
    times = np.arange(0.0, t_end, dt)
    for t in times:
        loop.observe(float(t), error_of_t(t), np.eye(3))
    return times


def test_a_constant_error_gives_the_hand_integrated_ramp():
    settings = ClosureLoopSettings(ki_xy=2.0, ki_z=3.0, lead_time=1.0, fade_in=0.3)
    e0 = np.array([0.010, -0.006, 0.004])
    gains = np.array([2.0, 2.0, 3.0])
    dt = 0.001  # fine steps: the loop integrates by left Riemann sums, the hand integral is exact
    loop = loop_with(settings)
    start = WINDOW[0] - 1.0
    checked, at_window = 0, {}
    for t in np.arange(0.0, WINDOW[1], dt):
        loop.observe(float(t), e0, np.eye(3))
        for mark in (WINDOW[0], WINDOW[0] + 0.2):
            if abs(t - mark) < dt / 2:
                at_window[mark] = loop.at(float(t))[0]
        if t >= start and int(round(t / dt)) % 50 == 0:
            c, dc, _ = loop.at(float(t) + dt / 2)  # between two measurements
            expected = -gains * e0 * integral_of_weight(float(t) + dt / 2, start, 0.3)
            np.testing.assert_allclose(c, expected, atol=float(np.max(gains * np.abs(e0))) * 2 * dt + 1e-12)
            weight = min(max((t - start) / 0.3, 0.0), 1.0)
            np.testing.assert_allclose(dc, -gains * e0 * (3 * weight ** 2 - 2 * weight ** 3), atol=1e-12)
            checked += 1
    assert checked >= 20
    # after the fade-in the ramp is -K e0 per second
    np.testing.assert_allclose(at_window[WINDOW[0] + 0.2] - at_window[WINDOW[0]], -gains * e0 * 0.2, atol=1e-4)


def test_nothing_happens_before_the_loop_starts_and_it_starts_at_zero_with_zero_slope():
    loop = loop_with(ClosureLoopSettings(ki_xy=2.5, lead_time=1.2, fade_in=0.3))
    fly(loop, lambda t: np.array([0.05, 0.0, 0.0]), WINDOW[0] - 1.2 + 1e-9)
    assert loop.updates <= 1
    c, dc, ddc = loop.at(WINDOW[0] - 1.2 - 0.01)
    assert not np.any(c) and not np.any(dc) and not np.any(ddc)
    # just after the start the slope grows from zero (the smoothstep's weight is ~3u^2)
    loop.observe(WINDOW[0] - 1.2 + 0.03, np.array([0.05, 0.0, 0.0]), np.eye(3))
    _, dc, _ = loop.at(WINDOW[0] - 1.2 + 0.031)
    assert abs(dc[0]) <= 2.5 * 0.05 * 3 * (0.03 / 0.3) ** 2 + 1e-12


def test_the_bounds_hold_and_the_integrator_does_not_wind_up():
    settings = ClosureLoopSettings(ki_xy=5.0, ki_z=5.0, lead_time=1.5, fade_in=0.2, max_offset=0.1, max_rate=0.25)
    loop = loop_with(settings)
    big = np.array([0.6, -0.4, 0.3])
    times = np.arange(0.0, WINDOW[0] + 0.1, DT)
    for t in times:
        loop.observe(float(t), big, np.eye(3))
        for s in (0.0, 0.5 * DT, 0.99 * DT):
            c, dc, _ = loop.at(float(t) + s)
            assert np.linalg.norm(c) <= 0.1 + 1e-12
            assert np.linalg.norm(dc) <= 0.25 + 1e-12
    c_bound, _, _ = loop.at(float(times[-1]))
    assert np.linalg.norm(c_bound) == pytest.approx(0.1, abs=1e-9)  # it got there ...
    assert loop.peak_rate == pytest.approx(0.25)
    # ... and when the error turns round, it leaves the bound at once (no wound-up excess)
    t = float(times[-1]) + DT
    loop.observe(t, -big, np.eye(3))
    loop.observe(t + DT, -big, np.eye(3))
    c_after, dc_after, _ = loop.at(t + DT + 0.001)
    assert np.linalg.norm(c_after) < 0.1 - 0.25 * DT * 0.9
    assert float(dc_after @ c_bound) < 0.0


def test_the_correction_is_continuous_frozen_after_the_closure_and_faded_out():
    settings = ClosureLoopSettings(ki_xy=3.0, ki_z=3.0, lead_time=1.0, fade_in=0.3, fade_out=0.4)
    loop = loop_with(settings)
    rng = np.random.default_rng(7)
    wander = lambda t: np.array([0.04 * np.sin(3 * t), 0.03 * np.cos(2 * t), 0.02]) + rng.normal(0, 0.002, 3)
    ts = np.arange(0.0, WINDOW[1] + 1.0, 0.001)
    values, rates = [], []
    next_measure = 0.0
    for t in ts:
        if t >= next_measure:  # measurements at 50 Hz, setpoints sampled at 1 kHz in between
            loop.observe(float(t), wander(t), np.eye(3))
            next_measure += DT
        c, dc, _ = loop.at(float(t))
        values.append(c)
        rates.append(dc)
    values, rates = np.array(values), np.array(rates)
    assert np.all(np.isfinite(values)) and np.all(np.isfinite(rates))
    # continuous: no step larger than the largest rate times the sample step
    steps = np.linalg.norm(np.diff(values, axis=0), axis=1)
    assert steps.max() <= settings.max_rate * 0.001 * 1.01 + 1e-12
    # the fed-forward rate is the position's rate (central differences, away from the kinks)
    numeric = np.gradient(values[:, 0], 0.001)
    inside = (ts > WINDOW[0] - 0.9) & (ts < WINDOW[1] + 0.3)
    assert np.mean(np.abs(numeric[inside] - rates[inside, 0])) < 0.01 * max(np.abs(rates[inside, 0]).max(), 1e-3)
    # frozen at the window's end (no measurement moves it), zero after the fade-out
    end = np.searchsorted(ts, WINDOW[1])
    frozen = values[end]
    assert np.linalg.norm(frozen) > 0.005
    # the fade lasts fade_out, or longer if the smoothstep's peak rate 1.5 |c| / T would pass max_rate
    fade = max(0.4, 1.5 * np.linalg.norm(frozen) / settings.max_rate)
    after = ts >= WINDOW[1] + fade + 0.001
    assert not np.any(values[after]) and not np.any(rates[after])
    half = np.searchsorted(ts, WINDOW[1] + fade / 2)
    np.testing.assert_allclose(values[half], 0.5 * frozen, atol=2e-4)  # the smoothstep's midpoint


def test_without_fresh_measurements_the_correction_holds_still():
    loop = loop_with(ClosureLoopSettings(ki_xy=1.5, lead_time=1.0, fade_in=0.3))
    fly(loop, lambda t: np.array([0.05, 0.0, 0.0]), WINDOW[0])
    t_k = loop.t_k
    assert np.linalg.norm(loop.at(t_k)[0]) > 0.01  # it has moved ...
    c_hold, dc_hold, _ = loop.at(t_k + HOLD + 0.2)  # ... and holds still without news
    c_later, _, _ = loop.at(t_k + HOLD + 0.3)
    assert not np.any(dc_hold)
    np.testing.assert_array_equal(c_hold, c_later)


def test_non_finite_measurements_are_skipped_and_nothing_non_finite_comes_out():
    loop = loop_with(ClosureLoopSettings(ki_xy=1.5, lead_time=1.0, fade_in=0.3))
    fly(loop, lambda t: np.array([0.02, 0.0, 0.0]), WINDOW[0] - 0.5)
    before = loop.at(WINDOW[0] - 0.5)[0].copy()
    for bad in (np.array([np.nan, 0.0, 0.0]), np.array([0.0, np.inf, 0.0])):
        loop.observe(WINDOW[0] - 0.49, bad, np.eye(3))
    loop.observe(WINDOW[0] - 0.48, np.zeros(3), np.full((3, 3), np.nan))
    assert loop.skipped == 3
    for t in np.linspace(0.0, WINDOW[1] + 1.0, 500):
        assert all(np.all(np.isfinite(x)) for x in loop.at(float(t)))
    assert np.all(np.isfinite(before))
    # a reference that fails is skipped too
    loop.reference = lambda t: np.array([np.nan, 0.0, 0.0])
    loop.observe(WINDOW[0] - 0.4, np.zeros(3), np.eye(3))
    assert loop.skipped == 4


@pytest.mark.parametrize("field, value", [("ki_xy", -1.0), ("ki_z", 11.0), ("lead_time", 0.0), ("max_offset", 0.0),
                                          ("max_rate", float("nan")), ("fade_out", float("inf"))])
def test_bad_settings_are_refused_by_name(field, value):
    from aerograsp import _core

    with pytest.raises(_core.InvalidParameterError, match=field):
        ClosureLoopSettings(**{field: value}).checked()


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("closure") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return out


def test_the_reference_is_the_planners_own_gripper_point(plan_dir):
    plan = load_plan_dir(str(plan_dir))
    trajectory = PlanTrajectory(plan)
    grasp = grasp_reference(plan, trajectory.grasp_window())
    gravity = float(plan.summary["vehicle"]["gravity"])
    with open(plan_dir / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    w0, w1 = trajectory.grasp_window()
    for row in rows[::25]:
        t = float(row["t"])
        expected = np.array([float(row[k]) for k in ("gripper_x", "gripper_y", "gripper_z")])
        np.testing.assert_allclose(plan_gripper(trajectory, t, grasp.offset_body, gravity), expected, atol=2e-3)
    # over the closure the plan's gripper is on the target (why the plan's point is the reference)
    for t in np.linspace(w0, w1, 7):
        assert np.linalg.norm(plan_gripper(trajectory, t, grasp.offset_body, gravity) - grasp.target(t)) < 0.01


def run_fly(plan_dir: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aerograsp.cli", "fly", str(plan_dir), "--autopilot", "px4",
                           "--dry-run", *extra], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("extra, option", [
    (["--closure-loop", "off", "--closure-loop-gains", "2,2"], "--closure-loop-gains"),  # tuning without the loop
    (["--control", "attitude", "--closure-loop-gains", "2,2"], "--closure-loop-gains"),  # auto is off there
    (["--closure-loop", "off", "--closure-loop-from", "1"], "--closure-loop-from"),
    (["--closure-loop", "on", "--control", "attitude"], "--closure-loop"),
    (["--closure-loop", "on", "--closure-loop-gains", "2,nan"], "--closure-loop-gains"),
    (["--closure-loop", "on", "--closure-loop-gains", "2"], "--closure-loop-gains"),
    (["--closure-loop", "on", "--closure-loop-gains=-1,2"], "--closure-loop-gains"),
    (["--closure-loop", "on", "--closure-loop-from", "0.1"], "--closure-loop-from"),   # shorter than the fade-in
    (["--closure-loop", "on", "--closure-loop-limits", "0.1,0"], "--closure-loop-limits"),
])
def test_bad_options_exit_2_naming_the_option(plan_dir, extra, option):
    done = run_fly(plan_dir, *extra)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith(f"error: {option}:"), done.stderr


def test_the_loop_is_on_by_default_for_px4_only_and_the_dry_run_names_it(plan_dir):
    for extra, named in ((["--closure-loop", "on"], True), ([], True), (["--closure-loop", "off"], False),
                         (["--control", "attitude"], False)):
        done = run_fly(plan_dir, *extra)
        assert done.returncode == 0, done.stderr
        assert ("(--closure-loop)" in done.stdout + done.stderr) == named, (extra, done.stdout)
    done = subprocess.run([sys.executable, "-m", "aerograsp.cli", "fly", str(plan_dir), "--autopilot", "ardupilot",
                           "--dry-run"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "(--closure-loop)" not in done.stdout + done.stderr, done.stdout
