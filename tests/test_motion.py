"""Scripted mover motions."""

import numpy as np
import pytest

from maapf_mj.motion import BackAndForth, Linear, Polynomial, Waypoints


def test_linear_moves_then_stops_at_the_end_of_its_track():
    m = Linear(start=(8.0, 14.0), velocity=(0.064, 0.0), duration=200.0)
    np.testing.assert_allclose(m.position(np.array([0.0, 100.0, 200.0, 500.0])),
                               [[8, 14], [14.4, 14], [20.8, 14], [20.8, 14]])


def test_back_and_forth_matches_the_paper_table4_mover():
    m = BackAndForth(a=(17.0, 8.0), b=(12.2, 17.6), speed=float(np.hypot(0.2, 0.4)))
    np.testing.assert_allclose(m.position(24.0), [12.2, 17.6], atol=1e-9)
    np.testing.assert_allclose(m.position(48.0), [17.0, 8.0], atol=1e-9)
    np.testing.assert_allclose(m.position(12.0), [14.6, 12.8], atol=1e-9)
    # speed is constant: equal time steps cover equal distance (away from turn-arounds)
    p = m.position(np.linspace(0, 20, 11))
    np.testing.assert_allclose(np.linalg.norm(np.diff(p, axis=0), axis=1), 2 * np.hypot(0.2, 0.4))


def test_waypoints_constant_speed_and_loop():
    m = Waypoints(points=((0.0, 0.0), (3.0, 0.0), (3.0, 4.0)), speed=1.0)
    np.testing.assert_allclose(m.position([0.0, 3.0, 5.0, 7.0, 99.0]),
                               [[0, 0], [3, 0], [3, 2], [3, 4], [3, 4]])
    loop = Waypoints(points=((0.0, 0.0), (2.0, 0.0)), speed=1.0, loop=True)
    np.testing.assert_allclose(loop.position([1.0, 3.0, 4.0, 5.0]), [[1, 0], [1, 0], [0, 0], [1, 0]])


def test_polynomial_holds_after_duration():
    m = Polynomial(x_coeffs=(3.0, 0.1), y_coeffs=(4.0, 0.0, 0.01), duration=10.0)
    np.testing.assert_allclose(m.position([0.0, 10.0, 20.0]), [[3, 4], [4, 5], [4, 5]])


@pytest.mark.parametrize("make, message", [
    (lambda: Linear(start=(0.0, 0.0), velocity=(1.0, 0.0), duration=0.0), "duration must be > 0 s, got 0.0"),
    (lambda: BackAndForth(a=(1.0, 1.0), b=(1.0, 1.0), speed=1.0), "a and b must differ"),
    (lambda: Waypoints(points=((0.0, 0.0),), speed=1.0), "points needs at least two [x, y] points"),
    (lambda: Polynomial(x_coeffs=(), y_coeffs=(1.0,), duration=1.0), "x_coeffs and y_coeffs need at least one coefficient each"),
])
def test_invalid_motions_say_why(make, message):
    with pytest.raises(ValueError) as info:
        make()
    assert str(info.value) == message
