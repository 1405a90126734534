"""The route's numba kernels (:func:`~maapf_mj.local.route.project_on_path`,
:func:`~maapf_mj.local.route.advance_along`, :func:`~maapf_mj.local.route.follow`,
:meth:`~maapf_mj.local.route.Route.advance`) give
bit for bit what the numpy formulas they replaced give — the references below, kept here as the
oracle — on random paths, including the degenerate cases a robot meets (standing on a node,
zero-length segments, a one-point path, a zero distance)."""

from __future__ import annotations

import numpy as np
import pytest

from maapf_mj.local.route import Route, advance_along, follow, project_on_path


def project_reference(path, p):
    if len(path) == 1:
        return 0, 0.0, float(np.hypot(*(path[0] - p)))
    a = path[:-1]
    ab = path[1:] - a
    ax, ay = a[:, 0], a[:, 1]
    abx, aby = ab[:, 0], ab[:, 1]
    len2 = abx * abx + aby * aby
    dot = (p[0] - ax) * abx + (p[1] - ay) * aby
    frac = np.minimum(np.maximum(dot / np.where(len2 > 0, len2, 1.0), 0.0), 1.0)
    dist = np.hypot(ax + frac * abx - p[0], ay + frac * aby - p[1])
    i = int(np.argmin(dist))
    return i, float(frac[i]), float(dist[i])


def advance_reference(path, p, distance, projection=None):
    target = path[0]
    if len(path) > 1:
        i, frac, _ = project_reference(path, p) if projection is None else projection
        foot = path[i] + frac * (path[i + 1] - path[i])
        end = i + 1
        while True:
            end = min(end + 8, len(path))
            rest = np.vstack([foot, path[i + 1:end]])
            arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest, axis=0).T))])
            if arc[-1] > distance or end == len(path):
                break
        s = min(distance, arc[-1])
        target = np.array([np.interp(s, arc, rest[:, 0]), np.interp(s, arc, rest[:, 1])])
    step = target - p
    n = float(np.hypot(*step))
    return p.copy() if n == 0 else p + step * min(1.0, distance / n)


def route_advance_reference(route, robot):
    x, y = robot[0], robot[1]
    lo = route.progress
    nodes = route.path[lo:lo + route.window + 1]
    progress = lo + int(np.argmin(np.hypot(nodes[:, 0] - x, nodes[:, 1] - y)))
    lo = max(progress - 1, 0)
    nodes = route.path[lo:lo + route.window + 1]
    if len(nodes) < 2:
        return progress, 0.0
    a, b = nodes[:-1], nodes[1:]
    ab = b - a
    ax, ay, abx, aby = a[:, 0], a[:, 1], ab[:, 0], ab[:, 1]
    dot = (x - ax) * abx + (y - ay) * aby
    frac = np.minimum(np.maximum(dot / np.maximum(abx * abx + aby * aby, 1e-12), 0), 1)
    fx, fy = ax + frac * abx, ay + frac * aby
    i = int(np.argmin(np.hypot(fx - x, fy - y)))
    return progress, float(route._arc_left[lo + i + 1] + np.hypot(b[i, 0] - fx[i], b[i, 1] - fy[i]))


def _paths(rng, n_paths):
    """Random polylines: grid-like A* paths (0.25 m steps, repeated nodes) and free ones."""
    for k in range(n_paths):
        n = int(rng.integers(1, 40))
        if k % 2:
            steps = rng.integers(-1, 2, size=(n, 2)) * 0.25
            path = np.cumsum(steps, axis=0) + rng.uniform(0, 30, 2)
        else:
            path = rng.uniform(-5, 35, size=(n, 2))
        yield path


def _points(rng, path):
    """Points near the path, on its nodes and on its segments."""
    yield rng.uniform(-5, 35, 2)
    yield path[rng.integers(len(path))] + rng.normal(0, 0.3, 2)
    yield path[rng.integers(len(path))].copy()
    if len(path) > 1:
        i = int(rng.integers(len(path) - 1))
        yield path[i] + rng.uniform() * (path[i + 1] - path[i])


def test_project_on_path_is_the_numpy_formula_bit_for_bit():
    rng = np.random.default_rng(7)
    for path in _paths(rng, 400):
        for p in _points(rng, path):
            got, want = project_on_path(path, p), project_reference(path, p)
            assert got == want and [np.signbit(v) for v in got[1:]] == [
                np.signbit(v) for v in want[1:]]


@pytest.mark.parametrize("distance", [0.0, 0.009, 0.25, 0.7, 3.0, 100.0])
def test_advance_along_is_the_numpy_formula_bit_for_bit(distance):
    rng = np.random.default_rng(11)
    for path in _paths(rng, 300):
        for p in _points(rng, path):
            want = advance_reference(path, p, distance)
            assert np.array_equal(advance_along(path, p, distance), want)
            if len(path) > 1:  # a given projection, also one not of this point (followable_start)
                for proj in (project_on_path(path, p), (0, 0.0, 0.0)):
                    got = advance_along(path, p, distance, proj)
                    assert np.array_equal(got, advance_reference(path, p, distance, proj))


@pytest.mark.parametrize("step", [0.0, 0.05, 0.7])
def test_follow_is_the_numpy_formula_stepped_bit_for_bit(step):
    rng = np.random.default_rng(13)
    for path in _paths(rng, 200):
        for p in _points(rng, path):
            want = [p]
            for _ in range(20):
                want.append(advance_reference(path, want[-1], step))
            assert np.array_equal(follow(path, p, step, 20), np.array(want))


def test_route_advance_is_the_numpy_formula_bit_for_bit():
    rng = np.random.default_rng(5)
    for path in _paths(rng, 300):
        if len(path) < 2:
            continue
        for window in (2, 5, 40):
            route, reference = Route(path, window), Route(path, window)
            for _ in range(12):
                robot = next(_points(rng, path)) if rng.uniform() < 0.5 else path[
                    min(route.progress + int(rng.integers(0, 4)), len(path) - 1)].copy()
                reference.progress, reference.left = route_advance_reference(reference, robot)
                route.advance(robot)
                assert (route.progress, route.left) == (reference.progress, reference.left)


def test_advance_along_refuses_an_empty_path():
    with pytest.raises(ValueError, match="^advance_along: the path is empty$"):
        advance_along(np.empty((0, 2)), np.zeros(2), 1.0)
    with pytest.raises(ValueError, match="^advance_along: the path is empty$"):
        follow(np.empty((0, 2)), np.zeros(2), 1.0, 3)
