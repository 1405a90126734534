"""Pure-pursuit tracking and differential-drive kinematics, without MuJoCo."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from maapf_mj.control import (
    DiffDrive, PathTracker, TrackCommand, TrackerParams, _length_kernel, _py_hypot,
    cross_track_error, point_at, project, pursue)


def _unicycle(path, params, pose, dt=0.02, steps=4000, drive=DiffDrive()):
    """Closed loop on an ideal unicycle through the wheel conversion; returns poses and xte."""
    x, y, yaw = pose
    s, poses, xtes = 0.0, [], []
    for _ in range(steps):
        cmd = pursue(path, (x, y), yaw, params, s_min=s)
        s = cmd.progress
        if cmd.at_goal:
            break
        v, w = drive.body_velocity(*drive.wheel_speeds(cmd.v, cmd.omega))
        x, y, yaw = x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt, yaw + w * dt
        poses.append((x, y, yaw))
        xtes.append(cmd.cross_track_error)
    return np.array(poses), np.array(xtes), cmd


def test_wheel_speeds_roundtrip_and_saturation_keeps_curvature():
    dd = DiffDrive(wheel_radius=0.07, track_width=0.3, max_wheel_speed=12.0)
    w = dd.wheel_speeds(0.4, 0.5)
    assert np.allclose(dd.body_velocity(*w), (0.4, 0.5))
    big = dd.wheel_speeds(2.0, 3.0)
    assert np.max(np.abs(big)) == pytest.approx(12.0)
    v, om = dd.body_velocity(*big)
    assert om / v == pytest.approx(1.5)
    spin = dd.wheel_speeds(0.0, 1.0)
    assert spin[0] == pytest.approx(-spin[1]) and spin[1] == pytest.approx(0.15 / 0.07)


def _wheel_speeds_reference(drive, v, omega):
    """DiffDrive.wheel_speeds as it was in Python before its kernel (the oracle)."""
    half = 0.5 * drive.track_width
    left, right = (v - omega * half) / drive.wheel_radius, (v + omega * half) / drive.wheel_radius
    peak = max(abs(left), abs(right))
    scale = drive.max_wheel_speed / peak if peak > drive.max_wheel_speed else 1.0
    return [left * scale, right * scale]


def test_wheel_speeds_kernel_is_its_python_formula_bit_for_bit():
    rng = np.random.default_rng(8)
    for _ in range(300):
        drive = DiffDrive(wheel_radius=float(rng.uniform(0.02, 0.3)),
                          track_width=float(rng.uniform(0.1, 1.0)),
                          max_wheel_speed=float(rng.uniform(1.0, 30.0)))
        vw = rng.normal(0.0, 1.0, (40, 2)) * 10.0 ** rng.uniform(-3.0, 1.5, (40, 1))
        vw[:4] = [[0.0, 0.0], [-0.0, 1.0], [1.0, -0.0], [drive.max_wheel_speed * drive.wheel_radius, 0.0]]
        for v, omega in vw.tolist():  # saturated and not, at the limit exactly, signed zeros
            got = drive.wheel_speeds(v, omega)
            assert got.tobytes() == np.array(_wheel_speeds_reference(drive, v, omega)).tobytes()


def test_project_and_point_at_on_an_l_path():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    assert project(path, (1.0, 0.3)) == pytest.approx((1.0, 0.3))
    assert project(path, (2.4, 1.0)) == pytest.approx((3.0, 0.4))
    assert np.allclose(point_at(path, 3.5), (2.0, 1.5))
    assert np.allclose(point_at(path, 99.0), (2.0, 2.0))
    assert cross_track_error(path, (-1.0, 0.0)) == pytest.approx(1.0)


def test_project_respects_progress_on_a_path_that_doubles_back():
    out_and_back = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 0.2], [0.0, 0.2]])
    s_first, _ = project(out_and_back, (1.0, 0.1))
    s_later, _ = project(out_and_back, (1.0, 0.1), s_min=6.0)
    assert s_first == pytest.approx(1.0)
    assert s_later == pytest.approx(7.2)


def test_pursue_reads_the_path_as_project_and_point_at_do():
    # pursue's one kernel call gives what the public functions give, bit for bit.
    rng = np.random.default_rng(11)
    params = TrackerParams()
    look = params.lookahead_distance
    for _ in range(200):
        path = np.cumsum(rng.normal(0.0, 1.0, (int(rng.integers(1, 9)), 2)), axis=0)
        xy, s_min = rng.normal(0.0, 3.0, 2), float(rng.uniform(0.0, 5.0))
        cmd = pursue(path, xy, 0.3, params, s_min=s_min, stop_at_end=False)
        s, _ = project(path, xy, s_min, 2.0 * look)
        assert cmd.progress == s
        assert cmd.cross_track_error == cross_track_error(path, xy)
        assert cmd.target.tolist() == point_at(path, s + look).tolist()


def _pursue_reference(path, xy, yaw, params, *, s_min, pitch, stop_at_end):
    """pursue as it was in Python before its kernel: the oracle of the kernel's arithmetic."""
    p = np.asarray(path, dtype=np.float64)
    qx, qy = float(xy[0]), float(xy[1])
    look = params.lookahead_distance
    s, _ = project(p, xy, s_min, 2.0 * look)
    xte = cross_track_error(p, xy)
    total = project(p, xy, math.inf)[0] if len(p) > 1 else 0.0
    remaining = total - s
    to_end = math.hypot(p[-1, 0] - qx, p[-1, 1] - qy)
    if stop_at_end and to_end <= params.goal_tolerance and remaining <= look:
        return TrackCommand(0.0, 0.0, p[-1].copy(), s, xte, remaining, True)
    tx, ty = point_at(p, s + look)
    target = np.array([tx, ty])
    c, si = math.cos(yaw), math.sin(yaw)
    x_r, y_r = c * (tx - qx) + si * (ty - qy), -si * (tx - qx) + c * (ty - qy)
    dist = math.hypot(x_r, y_r)
    alpha = math.atan2(y_r, x_r) if dist > 1e-9 else 0.0
    if abs(alpha) > params.turn_in_place:
        omega = max(-params.max_yaw_rate, min(params.max_yaw_rate, params.heading_gain * alpha))
        return TrackCommand(0.0, omega, target, s, xte, remaining, False)
    kappa = 2.0 * math.sin(alpha) / max(dist, 1e-6)
    v = params.cruise_speed * math.cos(alpha)
    if abs(kappa) > 1e-9:
        v = min(v, math.sqrt(params.max_lateral_accel / abs(kappa)), params.max_yaw_rate / abs(kappa))
    v /= 1.0 + params.slope_slowdown * abs(math.tan(pitch))
    if stop_at_end:
        v = min(v, math.sqrt(2.0 * params.decel * max(to_end - 0.5 * params.goal_tolerance, 0.0)))
    return TrackCommand(v, v * kappa, target, s, xte, remaining, False)


def test_pursue_is_its_python_formula_bit_for_bit():
    """The kernel against the Python it replaced, on every branch: on the way, turning on the
    spot, braking and stopped at the goal (paths of one to nine points, random poses)."""
    rng = np.random.default_rng(21)
    branches = set()
    for _ in range(3000):
        params = TrackerParams(cruise_speed=float(rng.uniform(0.2, 1.0)),
                               goal_tolerance=float(rng.choice([0.15, 2.0])))
        path = np.cumsum(rng.normal(0.0, 1.0, (int(rng.integers(1, 10)), 2)), axis=0)
        xy = path[-1] + rng.normal(0.0, 0.3, 2) if rng.random() < 0.2 else rng.normal(0.0, 3.0, 2)
        kw = dict(s_min=float(rng.uniform(0.0, 4.0)), pitch=float(rng.normal(0.0, 0.2)),
                  stop_at_end=bool(rng.random() < 0.7))
        yaw = float(rng.uniform(-4.0, 4.0))
        got, want = pursue(path, xy, yaw, params, **kw), _pursue_reference(path, xy, yaw, params, **kw)
        assert got.target.tolist() == want.target.tolist()
        assert (got.v, got.omega, got.progress, got.cross_track_error, got.remaining,
                got.at_goal) == (want.v, want.omega, want.progress, want.cross_track_error,
                                 want.remaining, want.at_goal)
        branches.add("goal" if got.at_goal else "turn" if got.v == 0.0 else "drive")
    assert branches == {"goal", "turn", "drive"}


def test_path_tracker_carries_progress_on_the_same_path_and_its_suffixes_only():
    # PathTracker.command is pursue with s_min = the last progress on the same array or an
    # equal copy, that progress less the dropped length on a suffix, 0 on any other path;
    # PathTracker.wheel_speeds is the same command turned into the drive's wheel speeds.
    rng = np.random.default_rng(5)
    path = np.cumsum(rng.uniform(0.2, 1.0, (12, 2)), axis=0)
    params, drive = TrackerParams(), DiffDrive()
    tracker = PathTracker(params)
    calls = [path, path, path.copy(), path[3:], path[3:].copy(), np.asfortranarray(path[3:]),
             path[5:].tolist(), path[::-1].copy(), path[::-1].copy(), path, path[:6].copy(), path]
    prev, s = None, 0.0
    for i, ref in enumerate(calls):
        p = np.asarray(ref, dtype=np.float64)
        k = len(prev) - len(p) if prev is not None else -1
        if k < 0 or not (prev[k:] == p).all():
            s = 0.0  # another path
        elif k:
            s = max(0.0, s - _length_kernel(prev[:k + 1]))  # a suffix: the dropped part
        xy = point_at(p, 0.8 + 0.3 * i) + rng.normal(0.0, 0.1, 2)
        want = pursue(p, xy, 0.4, params, s_min=s, pitch=0.05, stop_at_end=i % 2 == 0)
        if i % 3:
            got = tracker.command(ref, xy, 0.4, pitch=0.05, stop_at_end=i % 2 == 0)
            assert got[:2] + got[3:] == want[:2] + want[3:]
            assert got.target.tolist() == want.target.tolist()
        else:  # the same tracker, straight to wheel speeds
            wheels, xte = tracker.wheel_speeds(drive, ref, xy, 0.4, pitch=0.05,
                                               stop_at_end=i % 2 == 0)
            assert wheels.tobytes() == drive.wheel_speeds(want.v, want.omega).tobytes()
            assert xte == want.cross_track_error
        prev, s = p, want.progress


def test_the_kernels_hypot_is_pythons_math_hypot():
    """pursue's kernel computes Python's math.hypot (CPython's vector_norm), not the C library's
    hypot (which differs from it in ~0.5 % of these pairs), bit for bit on this interpreter."""
    rng = np.random.default_rng(2)
    e = rng.integers(-40, 40, (2, 100_000))
    a, b = rng.normal(0, 1, (2, 100_000)) * 2.0 ** e
    pairs = [*zip(a.tolist(), b.tolist()), *zip(rng.uniform(-20, 20, 2000).tolist(),
                                                 rng.uniform(-20, 20, 2000).tolist())]
    special = [0.0, -0.0, 5e-324, -1e-310, 2.2250738585072014e-308, 1.0, 3.0, -4.0, 1e308,
               math.inf, -math.inf, math.nan]
    pairs += [(x, y) for x in special for y in special]
    want = np.array([math.hypot(x, y) for x, y in pairs])
    got = np.array([_py_hypot(x, y) for x, y in pairs])
    if sys.version_info[:2] == (3, 11):  # the interpreter whose vector_norm the kernel is
        assert got.tobytes() == want.tobytes()
    else:  # later CPythons square by fma: the same correctly rounded result nearly always
        np.testing.assert_array_max_ulp(got[np.isfinite(want)], want[np.isfinite(want)], 1)
    assert np.count_nonzero(np.hypot(a, b) != want[:len(a)]) > 20  # the C hypot is not it (49)


def test_straight_line_ahead_goes_full_speed_with_no_turn():
    cmd = pursue(np.array([[0.0, 0.0], [10.0, 0.0]]), (0.0, 0.0), 0.0, TrackerParams())
    assert cmd.v == pytest.approx(0.5) and cmd.omega == pytest.approx(0.0)
    assert not cmd.at_goal


def test_target_behind_turns_on_the_spot_toward_it():
    cmd = pursue(np.array([[0.0, 0.0], [-5.0, 0.1]]), (0.0, 0.0), 0.0, TrackerParams())
    assert cmd.v == 0.0 and cmd.omega > 0
    cmd = pursue(np.array([[0.0, 0.0], [-5.0, -0.1]]), (0.0, 0.0), 0.0, TrackerParams())
    assert cmd.v == 0.0 and cmd.omega < 0


def test_slows_for_turns_and_slopes():
    p = TrackerParams()
    straight = pursue(np.array([[0.0, 0.0], [5.0, 0.0]]), (0.0, 0.0), 0.0, p)
    bend = pursue(np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 5.0]]), (0.0, 0.0), 0.0, p)
    uphill = pursue(np.array([[0.0, 0.0], [5.0, 0.0]]), (0.0, 0.0), 0.0, p, pitch=0.3)
    assert bend.v < straight.v and abs(bend.omega) <= p.max_yaw_rate + 1e-12
    assert bend.v ** 2 * abs(bend.omega / bend.v) <= p.max_lateral_accel + 1e-9
    assert uphill.v == pytest.approx(straight.v / (1 + math.tan(0.3)))


def test_brakes_and_stops_at_the_goal_but_not_at_a_waypoint():
    p = TrackerParams()
    path = np.array([[0.0, 0.0], [0.5, 0.0]])
    near = pursue(path, (0.3, 0.0), 0.0, p)
    assert 0 < near.v < p.cruise_speed
    assert near.v <= math.sqrt(2 * p.decel * 0.2) + 1e-12
    passing = pursue(path, (0.3, 0.0), 0.0, p, stop_at_end=False)
    assert passing.v == pytest.approx(p.cruise_speed)
    done = pursue(path, (0.45, 0.02), 0.0, p)
    assert done.at_goal and done.v == 0.0 and done.omega == 0.0


def test_closed_loop_follows_a_zigzag_and_stops_at_its_end():
    path = np.array([[0, 0], [3, 0], [3, 3], [6, 3], [8, 0], [11, 0]], dtype=float)
    poses, xte, last = _unicycle(path, TrackerParams(), (0.0, -0.3, 0.3))
    assert last.at_goal
    assert np.hypot(*(poses[-1, :2] - path[-1])) <= TrackerParams().goal_tolerance
    # Pure pursuit cuts corners by about the look-ahead's sagitta: at a 90° turn with
    # L = 0.8 m that is ≤ L·(1 − 1/√2) ≈ 0.24 m (measured 0.17 m, median 0.044 m).
    assert xte[50:].max() < 0.3
    assert np.median(xte[50:]) < 0.08


def test_invalid_params_and_paths_are_rejected():
    with pytest.raises(ValueError, match="cruise_speed must be > 0"):
        TrackerParams(cruise_speed=0.0)
    with pytest.raises(ValueError, match="track_width must be > 0"):
        DiffDrive(track_width=-1.0)
    with pytest.raises(ValueError, match=r"path must be a non-empty \(K, 2\) array"):
        pursue(np.zeros((0, 2)), (0, 0), 0.0)
