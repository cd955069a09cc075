"""fly --learn-from: earlier flights' mean tracking error, smoothed, subtracted from the setpoints.

Flights are written here as flight.json + flight.csv with a known error profile; the learned
offset must be its negation (away from the smoothing's reach), its derivatives the profile's,
and flights of another plan or flights that did not complete are refused by name."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import aerograsp
from aerograsp.mavlink.flight.corrections.learned_correction import LearnedCorrection

START, END = 0.0, 4.0


def error_profile(t: np.ndarray) -> np.ndarray:
    """A smooth miss: 0.2 m behind along x mid-plan, 0.05 m above late."""
    return np.column_stack([0.2 * np.sin(np.pi * t / END) ** 2, 0.0 * t, 0.05 * (t / END) ** 3])


def write_flight(directory: Path, noise: float, seed: int, end: float = END, status: str = "completed") -> Path:
    directory.mkdir(parents=True)
    (directory / "flight.json").write_text(json.dumps({"status": status, "plan_start": START, "plan_end": end}))
    rng = np.random.default_rng(seed)
    t = np.arange(START, end, 0.02)
    ref = np.column_stack([np.cos(t), np.sin(t), 2.0 + 0.0 * t])
    p = ref + error_profile(t) + rng.normal(0.0, noise, (len(t), 3))
    with open(directory / "flight.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "source", "stage", "phase", "x", "y", "z", "x_ref", "y_ref", "z_ref"])
        w.writerow([-1.0, "estimate", "settle", "-", 9, 9, 9, 0, 0, 0])  # not the plan: ignored
        for i, ti in enumerate(t):
            w.writerow([ti, "estimate", "plan", "-", *p[i], *ref[i]])
            w.writerow([ti, "truth", "plan", "-", 5, 5, 5, *ref[i]])  # the truth is not what the vehicle chased
    return directory


def test_the_learned_offset_is_the_negated_mean_error(tmp_path):
    flights = [write_flight(tmp_path / f"f{i}", noise=0.01, seed=i) for i in range(4)]
    learned = LearnedCorrection.from_flights(flights, START, END)
    for t in np.linspace(0.5, 3.5, 7):
        dp, dv, da = learned.at(t)
        np.testing.assert_allclose(dp, -error_profile(np.array([t]))[0], atol=0.01)
        h = 1e-4
        slope = -(error_profile(np.array([t + h])) - error_profile(np.array([t - h])))[0] / (2 * h)
        np.testing.assert_allclose(dv, slope, atol=0.05)
    assert learned.describe()["flights"] == [str(f) for f in flights]


def test_the_noise_of_one_flight_is_smoothed_out(tmp_path):
    learned = LearnedCorrection.from_flights([write_flight(tmp_path / "f", noise=0.02, seed=7)], START, END)
    # 2 cm white noise at 50 Hz, smoothed over ~0.1 s: well under 2 cm left
    residual = [learned.at(t)[0] + error_profile(np.array([t]))[0] for t in np.linspace(0.5, 3.5, 31)]
    assert np.sqrt(np.mean(np.square(residual))) < 0.012


@pytest.mark.parametrize("kind", ["other plan", "aborted", "missing"])
def test_a_flight_that_cannot_teach_is_bad_input(tmp_path, kind):
    if kind == "other plan":
        flight = write_flight(tmp_path / "f", 0.0, 0, end=END + 0.5)
    elif kind == "aborted":
        flight = write_flight(tmp_path / "f", 0.0, 0, status="VehicleAbortError")
    else:
        flight = tmp_path / "nothing"
    with pytest.raises(aerograsp.InvalidParameterError) as info:
        LearnedCorrection.from_flights([flight], START, END)
    assert info.value.field == "--learn-from"


def test_the_fed_forward_acceleration_is_not_the_noise(tmp_path):
    # 5 mm of estimate noise (the stand-in's flights) must not become m/s^2 of acceleration
    learned = LearnedCorrection.from_flights([write_flight(tmp_path / "f", noise=0.005, seed=3)], START, END)
    true = [np.linalg.norm(-(error_profile(np.array([t + 1e-3])) - 2 * error_profile(np.array([t]))
                             + error_profile(np.array([t - 1e-3])))[0] / 1e-6) for t in np.linspace(0.5, 3.5, 31)]
    got = [np.linalg.norm(learned.at(t)[2]) for t in np.linspace(0.5, 3.5, 31)]
    assert max(got) < max(true) + 0.3


def test_a_learned_flight_teaches_its_correction_minus_its_error(tmp_path):
    first = write_flight(tmp_path / "first", noise=0.0, seed=0)
    second = write_flight(tmp_path / "second", noise=0.0, seed=0)  # the same error again ...
    summary = json.loads((second / "flight.json").read_text())
    summary["learned_correction"] = {"flights": [str(first)]}  # ... although it flew corrected by -e
    (second / "flight.json").write_text(json.dumps(summary))
    once = LearnedCorrection.from_flights([first], START, END)
    twice = LearnedCorrection.from_flights([second], START, END)
    for t in np.linspace(0.5, 3.5, 7):  # u2 = u1 - e = -2 e
        np.testing.assert_allclose(twice.at(t)[0], 2.0 * once.at(t)[0], atol=1e-9)
