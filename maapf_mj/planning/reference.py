"""The pure-Python reference of :mod:`maapf_mj.planning.kernels`: the same search, written
plainly with dicts and :mod:`heapq` (slow; for tests and for reading).

States are keyed and ordered exactly as in the kernels (``(f, −g, state id)``), so on the same
floating-point step costs both pop the same states in the same order.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from maapf_mj.planning.moves import DC, DR, NO_DIR, SUBSTATES, SQRT2M1

_DIRS = [(int(dr), int(dc)) for dr, dc in zip(DR, DC)]


def search(heights, blocked, f2, spacing, sr, sc, gr, gc, w_length, w_proximity,
           w_smoothness, w_steering, w_slope, penalty, turn_violates, slope_lo, slope_hi,
           heuristic_weight, prune):
    """The state search of :func:`~maapf_mj.planning.kernels.search_states`; with
    ``w_steering = w_slope = 0`` it is also :func:`~maapf_mj.planning.kernels.search_nodes`
    (every state then has direction "none" and no flags: the state is the node)."""
    rows, cols = heights.shape
    z = heights.tolist()
    free = (~np.asarray(blocked, dtype=bool)).tolist()
    prox = f2.tolist()
    zg = z[gr][gc]
    scale = heuristic_weight * w_length
    track_dir = w_steering > 0
    # Without steering or slope terms the kernel used is search_nodes, whose state ids are nodes.
    per_node = SUBSTATES if (w_steering > 0 or w_slope > 0) else 1

    def h(r, c):
        dr, dc = abs(r - gr), abs(c - gc)
        octile = (max(dr, dc) + SQRT2M1 * min(dr, dc)) * spacing
        dz = z[r][c] - zg
        return scale * max(octile, math.sqrt((dr * spacing) ** 2 + (dc * spacing) ** 2 + dz * dz))

    def f3(r0, c0, r1, c1):
        if (r1, c1) == (gr, gc):
            return 0.0
        a = ((c0 - gc) * spacing, (r0 - gr) * spacing, z[r0][c0] - zg)
        b = ((c1 - gc) * spacing, (r1 - gr) * spacing, z[r1][c1] - zg)
        cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        norm = math.sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2])
        return math.atan2(norm, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / math.pi

    def sid(r, c, d, t, v):
        node = r * cols + c
        return node if per_node == 1 else node * SUBSTATES + ((d << 2) | (t << 1) | v)

    start = (sr, sc, NO_DIR, 0, 0)
    g = {sid(*start): 0.0}
    came: dict[int, tuple] = {}
    closed = set()
    states = {sid(*start): start}
    heap = [(h(sr, sc), -0.0, sid(*start))]
    expanded = 0
    while heap:
        _, neg_g, s = heapq.heappop(heap)
        if s in closed:
            continue
        closed.add(s)
        gs = -neg_g
        r, c, d0, t0, v0 = states[s]
        if (r, c) == (gr, gc):
            path = [(r, c)]
            while s in came:
                s = came[s]
                path.append(states[s][:2])
            return np.array(path[::-1], dtype=np.int64), gs, expanded
        if prune and per_node > 1 and _dominated(g, states, s, gs, w_steering, penalty):
            continue
        expanded += 1
        for d, (dr, dc) in enumerate(_DIRS):
            r1, c1 = r + dr, c + dc
            if not (0 <= r1 < rows and 0 <= c1 < cols and free[r1][c1]):
                continue
            if dr and dc and not (free[r1][c] and free[r][c1]):
                continue
            hd = spacing * (math.sqrt(2.0) if dr and dc else 1.0)
            dz = z[r1][c1] - z[r][c]
            step = w_length * math.sqrt(hd * hd + dz * dz) + w_proximity * prox[r1][c1]
            if w_smoothness > 0:
                step += w_smoothness * f3(r, c, r1, c1)
            t1, v1 = t0, v0
            if track_dir and d0 != NO_DIR:
                m = (d - d0) % 8
                if turn_violates[min(m, 8 - m)]:
                    step += w_steering * (1.0 if t0 else penalty + 1.0)
                    t1 = 1
            if w_slope > 0:
                beta = math.atan(dz / hd)
                if beta < slope_lo or beta > slope_hi:
                    step += w_slope * (1.0 if v0 else penalty + 1.0)
                    v1 = 1
            nxt = (r1, c1, d if track_dir else NO_DIR, t1, v1)
            s1 = sid(*nxt)
            if s1 in closed:
                continue
            g1 = gs + step
            if g1 < g.get(s1, math.inf):
                g[s1] = g1
                came[s1] = s
                states[s1] = nxt
                heapq.heappush(heap, (g1 + h(r1, c1), -g1, s1))
    return np.empty((0, 2), dtype=np.int64), math.inf, expanded


def _dominated(g, states, s, gs, w_steering, penalty):
    """The kernels' dominance rule (see :func:`~maapf_mj.planning.kernels.search_states`)."""
    node, sub = divmod(s, SUBSTATES)
    d0, t0, v0 = sub >> 2, (sub >> 1) & 1, sub & 1
    for other in range(SUBSTATES):
        ga = g.get(node * SUBSTATES + other)
        if other == sub or ga is None:
            continue
        da, ta, va = other >> 2, (other >> 1) & 1, other & 1
        if ta < t0 or va < v0:
            continue
        if da in (d0, NO_DIR):
            margin = 0.0
        else:
            margin = w_steering * (1.0 if ta else penalty + 1.0)
        if ga + margin <= gs:
            return True
    return False
