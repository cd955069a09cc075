"""The start correction (fly re-plans the transfer in from the measured state): boundary
conditions checked directly, derivatives against finite differences of the position."""
import numpy as np
import pytest

import aerograsp
from aerograsp.mavlink.flight.corrections.start_correction import StartCorrection

OFFSET = np.array([0.3, -0.2, 0.1])
VELOCITY = np.array([-0.25, 0.4, 0.05])


def correction() -> StartCorrection:
    return StartCorrection.between(1.0, 3.2, OFFSET, VELOCITY)


def test_starts_at_the_measured_state_with_zero_added_acceleration():
    c, dc, ddc = correction().at(1.0)
    np.testing.assert_allclose(c, OFFSET, atol=1e-12)
    np.testing.assert_allclose(dc, VELOCITY, atol=1e-12)
    np.testing.assert_allclose(ddc, 0.0, atol=1e-12)


@pytest.mark.parametrize("t", [3.2, 3.5, 10.0, 0.5])
def test_is_zero_from_the_closure_on_and_before_the_start(t):
    for part in correction().at(t):
        np.testing.assert_array_equal(part, 0.0)


def test_vanishes_smoothly_at_the_closure():
    # 1 ms before t1, c, c' and c'' are O(d^3), O(d^2), O(d) of the remaining fraction d:
    # no step in position, velocity or acceleration when the closure starts
    c, dc, ddc = correction().at(3.2 - 1e-3)
    assert np.linalg.norm(c) < 1e-8 and np.linalg.norm(dc) < 1e-5 and np.linalg.norm(ddc) < 1e-2


def test_derivatives_match_finite_differences():
    k, h = correction(), 1e-5
    for t in np.linspace(1.05, 3.15, 17):
        c_minus, c_plus = k.at(t - h)[0], k.at(t + h)[0]
        v_minus, v_plus = k.at(t - h)[1], k.at(t + h)[1]
        np.testing.assert_allclose(k.at(t)[1], (c_plus - c_minus) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(k.at(t)[2], (v_plus - v_minus) / (2 * h), atol=1e-5)


def test_jerk_is_the_derivative_of_the_acceleration_and_zero_outside():
    k, h = correction(), 1e-5
    for t in np.linspace(1.05, 3.15, 17):
        a_minus, a_plus = k.at(t - h)[2], k.at(t + h)[2]
        np.testing.assert_allclose(k.jerk(t), (a_plus - a_minus) / (2 * h), atol=1e-4)
    for t in (0.5, 3.2, 10.0):
        np.testing.assert_array_equal(k.jerk(t), 0.0)


def test_peak_acceleration_bounds_every_sample():
    k = correction()
    peak = k.peak_acceleration()
    assert peak > 0.0
    assert all(np.linalg.norm(k.at(t)[2]) <= peak * (1 + 1e-3) for t in np.linspace(1.0, 3.2, 1000))


@pytest.mark.parametrize("t0, t1, offset, field", [
    (1.0, 1.0, OFFSET, "start_correction.window"),
    (2.0, 1.0, OFFSET, "start_correction.window"),
    (1.0, 2.0, [np.nan, 0, 0], "start_correction.state"),
])
def test_bad_input_is_a_typed_error(t0, t1, offset, field):
    with pytest.raises(aerograsp.InvalidParameterError) as info:
        StartCorrection.between(t0, t1, offset, VELOCITY)
    assert info.value.field == field
