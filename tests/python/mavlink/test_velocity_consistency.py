"""The attitude loop's velocity made consistent with the reported position: a velocity reported
with a bias against the position's own rate (written out here as the derivative of a known
path) gets that bias back, and a consistent one gets nothing."""
import math

import numpy as np
import pytest

import aerograsp
from aerograsp.mavlink.flight.velocity_consistency import VelocityConsistency


def path(t: float):
    """A smooth path and its exact derivative."""
    p = np.array([2.0 * math.sin(1.3 * t), 0.5 * t * t, -math.cos(0.7 * t)])
    v = np.array([2.6 * math.cos(1.3 * t), t, 0.7 * math.sin(0.7 * t)])
    return p, v


def feed(filt: VelocityConsistency, bias: np.ndarray, t_end: float = 3.0, rate: float = 50.0) -> None:
    for t in np.arange(0.0, t_end, 1.0 / rate):
        p, v = path(float(t))
        filt.observe(float(t), p, v + bias)


def test_a_biased_velocity_gets_the_bias_back():
    bias = np.array([0.15, -0.08, 0.03])
    f = VelocityConsistency(0.5)
    feed(f, bias)
    np.testing.assert_allclose(f.bias(), -bias, atol=2e-3)  # v + b is the position's rate again


def test_a_consistent_velocity_is_left_alone_and_only_the_window_counts():
    f = VelocityConsistency(0.5)
    feed(f, np.zeros(3))
    np.testing.assert_allclose(f.bias(), 0.0, atol=2e-3)
    # a bias that stopped more than a window ago is forgotten
    g = VelocityConsistency(0.5)
    for t in np.arange(0.0, 3.0, 0.02):
        p, v = path(float(t))
        g.observe(float(t), p, v + (np.array([0.3, 0.0, 0.0]) if t < 2.0 else 0.0))
    np.testing.assert_allclose(g.bias(), 0.0, atol=2e-3)


def test_nothing_until_half_a_window_and_bad_samples_are_ignored():
    f = VelocityConsistency(0.5)
    assert not f.bias().any()
    feed(f, np.array([0.2, 0.0, 0.0]), t_end=0.2)
    assert not f.bias().any()  # 0.18 s of samples: not yet half the window
    f.observe(0.3, np.array([np.nan, 0.0, 0.0]), np.zeros(3))
    f.observe(0.1, *path(0.1))  # out of order
    feed_more = VelocityConsistency(0.5)
    feed(feed_more, np.array([0.2, 0.0, 0.0]), t_end=0.2)
    assert len(f._samples) == len(feed_more._samples)


@pytest.mark.parametrize("window", [0.0, -1.0, float("nan")])
def test_a_bad_window_is_a_typed_error(window):
    with pytest.raises(aerograsp.InvalidParameterError) as info:
        VelocityConsistency(window)
    assert info.value.field == "velocity_window"


@pytest.mark.parametrize("value", ["-0.1", "6", "nan"])
def test_fly_refuses_a_bad_loop_velocity_window_naming_the_option(tmp_path, capsys, value):
    from pathlib import Path

    from aerograsp import cli

    root = Path(__file__).resolve().parents[3]
    plan = tmp_path / "plan"
    assert cli.main(["plan", str(root / "examples" / "paper_a_px4.yaml"), "-o", str(plan), "-q"]) == 0
    code = cli.main(["fly", str(plan), "--autopilot", "px4", "--control", "attitude", "--dry-run",
                     "--loop-velocity-window", value])
    assert code == 2
    assert "--loop-velocity-window" in capsys.readouterr().err
