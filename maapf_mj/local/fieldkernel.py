"""The one-point kernel of :func:`maapf_mj.local.apf.field_forces`: the forces of the field at
one point (every step of a local field's integration, every tick's forces) in plain float
arithmetic, the same operations in the same order as the batched numpy formulas of
:mod:`~maapf_mj.local.apf` (``attractive_force``, ``repulsive_force``), so bit for bit their
results (``tests/test_apf.py`` compares them on random local maps). Its own module: loading a
scenario reads :class:`~maapf_mj.local.apf.ApfParams` and must not load numba."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from maapf_mj.gridmap import DMIN_FLOOR


@njit(cache=True, nogil=True)
def _pairwise_block(a, lo, n):  # pragma: no cover - compiled
    """numpy's pairwise summation of ``a[lo:lo + n]`` for ``n ≤ 128``: 8 accumulators."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        r0, r1, r2, r3 = r0 + a[lo + i], r1 + a[lo + i + 1], r2 + a[lo + i + 2], r3 + a[lo + i + 3]
        r4, r5, r6, r7 = r4 + a[lo + i + 4], r5 + a[lo + i + 5], r6 + a[lo + i + 6], r7 + a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, nogil=True)
def pairwise_sum(a):  # pragma: no cover - compiled
    """``np.sum(a)`` of a 1-D array in numpy's order: blocks of ≤ 128 (:func:`_pairwise_block`)
    added up the tree numpy's recursion builds (halves cut to multiples of 8), walked with a
    stack (a cached numba function cannot call a recursive one)."""
    n = a.shape[0]
    if n <= 128:
        return _pairwise_block(a, 0, n)
    los, ns = np.empty(64, np.int64), np.empty(64, np.int64)
    right_next, left_sum = np.zeros(64, np.bool_), np.empty(64)
    top, los[0], ns[0] = 0, 0, n
    while True:
        while ns[top] > 128:  # descend into the left half
            half = ns[top] // 2
            half -= half % 8
            right_next[top] = False
            los[top + 1], ns[top + 1] = los[top], half
            top += 1
        val = _pairwise_block(a, los[top], ns[top])
        while True:  # hand the value up: to a parent waiting for its right half, or finish
            top -= 1
            if top < 0:
                return val
            if not right_next[top]:
                left_sum[top], right_next[top] = val, True
                half = ns[top] // 2
                half -= half % 8
                los[top + 1], ns[top + 1] = los[top] + half, ns[top] - half
                top += 1
                break
            val = left_sum[top] + val


@njit(cache=True, nogil=True)
def _power(x, e):  # pragma: no cover - compiled
    """``x ** e`` as numpy's fast path for an array and e in 0, 1, 2."""
    if e == 0.0:
        return 1.0
    return x if e == 1.0 else x * x


@njit(cache=True, nogil=True)
def forces_at(p, goal, obs, consts):  # pragma: no cover - compiled
    """(3, 2): ``attractive_force``, ``repulsive_force`` and their sum at the point ``p`` (2,)
    for ``goal`` (2,) among ``obs`` (K, 3), the same operations in the same order (``np.einsum``'s
    sum over the obstacles is sequential from 0, ``np.sum``'s pairwise). ``consts``: margin,
    ε, l, η, r, improved (1.0 or 0.0), n and ``L**n`` (one array: a cheaper call than eight
    arguments)."""
    px, py, gx, gy = p[0], p[1], goal[0], goal[1]
    margin, eps, l, eta, r = consts[0], consts[1], consts[2], consts[3], consts[4]
    improved, n, length_n = consts[5] != 0.0, consts[6], consts[7]
    out = np.zeros((3, 2))
    tgx, tgy = gx - px, gy - py
    fx, fy = eps * tgx, eps * tgy
    if improved:
        rho = math.hypot(tgx, tgy)
        if rho > l:
            fx, fy = l * fx / rho, l * fy / rho
    guide, slope = 1.0, 0.0
    if improved:
        rho2 = (0.0 + tgx * tgx) + tgy * tgy
        guide = _power(rho2, 0.5 * n) / length_n
        if n != 0.0 and rho2 > 0:
            slope = 0.5 * n * _power(rho2, 0.5 * n - 1.0) / length_n
    k_n = obs.shape[0]
    sq = np.empty(k_n)
    pushx, pushy = 0.0, 0.0
    for k in range(k_n):
        dx, dy = px - obs[k, 0], py - obs[k, 1]
        dist = math.hypot(dx, dy)
        nx, ny = (dx / dist, dy / dist) if dist > 0 else (1.0, 0.0)
        gap = dist - obs[k, 2] - margin
        gap = gap if gap > DMIN_FLOOR or gap != gap else DMIN_FLOOR  # np.maximum
        excess = 1.0 / gap - 1.0 / r if gap <= r else 0.0
        w = eta * excess * guide / (gap * gap) if improved else eta * excess / (gap * gap)
        pushx += w * nx
        pushy += w * ny
        sq[k] = eta * (excess * excess)
    rx, ry = pushx, pushy
    if improved:
        pull = pairwise_sum(sq) * slope
        rx, ry = pushx + pull * tgx, pushy + pull * tgy
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = fx, fy, rx, ry
    out[2, 0], out[2, 1] = fx + rx, fy + ry
    return out


@njit(cache=True, nogil=True)
def inside(q, obs, margin):  # pragma: no cover - compiled
    """(K,) bool: the point ``q`` (2,) lies inside the cylinders ``obs`` (K, 3) grown by
    ``margin``, ``np.hypot(*(q - obs[:, :2]).T) < obs[:, 2] + margin`` (the local field's test
    of every step)."""
    out = np.empty(obs.shape[0], dtype=np.bool_)
    for k in range(obs.shape[0]):
        out[k] = math.hypot(q[0] - obs[k, 0], q[1] - obs[k, 1]) < obs[k, 2] + margin
    return out


@njit(cache=True, nogil=True)
def hypot(x, y):  # pragma: no cover - compiled
    """``np.hypot`` of two floats — the C library's ``hypot``, as ``math.hypot`` in numba is
    (Python's own ``math.hypot`` is not) — without numpy's cost for a scalar call (0.56 →
    0.16 µs)."""
    return math.hypot(x, y)
