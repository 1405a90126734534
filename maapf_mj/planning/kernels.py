"""The A* search kernels, compiled with numba (``cache=True``: compiled once per machine).

Two kernels of one algorithm (``MAAPF_SPEC.md`` §2), 8-connected, no corner cutting:

- :func:`search_nodes`: the state is the node. Exact when steering and slope are off
  (``w4 = w5 = 0``): then every remaining term (F1, F2, F3) depends on the step alone.
- :func:`search_states`: the state is (node, incoming direction, turn-violated, slope-violated),
  which makes F4's turn and both one-off ``S`` charges step costs; exact over all walks.
  The direction is tracked only when ``w4 > 0`` (else it is the "none" direction 8), a flag
  only when its term is on, so unused state components collapse.

Both pop states in the order ``(f, −g, state id)``, so the result is deterministic, and stop at
the first goal state popped (``f = g + w·h`` with the consistent ``h`` of
:func:`heuristic`, so that state's ``g`` is optimal when ``w = 1``). The plain-Python
:mod:`maapf_mj.planning.reference` runs the same algorithm with dicts and ``heapq``.

Directions and state layout: :mod:`maapf_mj.planning.moves`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from maapf_mj.planning.moves import DC, DR, NO_DIR, SQRT2M1, SUBSTATES


@njit(cache=True, inline="always")
def heuristic(r, c, gr, gc, heights, spacing, scale):
    """``scale · max(octile distance, 3D distance)`` to the goal (m): consistent for F1 on an
    8-connected grid (each step is at least as long horizontally as its octile drop, and at
    least its 3D chord)."""
    dr = abs(r - gr)
    dc = abs(c - gc)
    octile = (max(dr, dc) + SQRT2M1 * min(dr, dc)) * spacing
    dz = heights[r, c] - heights[gr, gc]
    eu = math.sqrt((dr * spacing) ** 2 + (dc * spacing) ** 2 + dz * dz)
    return scale * max(octile, eu)


@njit(cache=True, inline="always")
def smoothness(r0, c0, r1, c1, gr, gc, heights, spacing):
    """``f3`` of the step (r0, c0) → (r1, c1): its angle at the goal over π (eqs. 7–8), 0 when
    the step ends at the goal."""
    if r1 == gr and c1 == gc:
        return 0.0
    zg = heights[gr, gc]
    ax = (c0 - gc) * spacing
    ay = (r0 - gr) * spacing
    az = heights[r0, c0] - zg
    bx = (c1 - gc) * spacing
    by = (r1 - gr) * spacing
    bz = heights[r1, c1] - zg
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    # atan2(|a × b|, a · b): the arccos of eq. 8, accurate also for nearly collinear steps.
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) / math.pi


# The open list: a binary heap of rows (f, g, state id) in one (capacity, 3) array, ordered by
# smaller f, then larger g, then smaller id. The kernels grow it with _grow before a push when
# full (returning arrays from the push itself costs reference counting on every call).


@njit(cache=True, inline="always")
def _before(heap, i, f, g, s):
    """Whether heap row ``i`` comes before the entry ``(f, g, s)``."""
    return heap[i, 0] < f or (heap[i, 0] == f and (heap[i, 1] > g or (heap[i, 1] == g and heap[i, 2] < s)))


@njit(cache=True, inline="always")
def _push(heap, size, f, g, s):
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if _before(heap, parent, f, g, s):
            break
        heap[i, 0] = heap[parent, 0]
        heap[i, 1] = heap[parent, 1]
        heap[i, 2] = heap[parent, 2]
        i = parent
    heap[i, 0] = f
    heap[i, 1] = g
    heap[i, 2] = s
    return size + 1


@njit(cache=True, inline="always")
def _pop(heap, size):
    """Remove the first entry; returns its g, its state id and the new size."""
    g_top = heap[0, 1]
    s_top = np.int64(heap[0, 2])
    size -= 1
    f = heap[size, 0]
    g = heap[size, 1]
    s = heap[size, 2]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and (heap[right, 0] < heap[child, 0] or (heap[right, 0] == heap[child, 0] and (
                heap[right, 1] > heap[child, 1] or (heap[right, 1] == heap[child, 1]
                                                    and heap[right, 2] < heap[child, 2])))):
            child = right
        if not _before(heap, child, f, g, s):
            break
        heap[i, 0] = heap[child, 0]
        heap[i, 1] = heap[child, 1]
        heap[i, 2] = heap[child, 2]
        i = child
    if size > 0:
        heap[i, 0] = f
        heap[i, 1] = g
        heap[i, 2] = s
    return g_top, s_top, size


@njit(cache=True)
def _grow(heap):
    return np.concatenate((heap, np.empty_like(heap)))


@njit(cache=True, inline="always")
def _step_cost(heights, f2, spacing, r, c, r1, c1, d, gr, gc, w_length, w_proximity, w_smoothness):
    """The part of a step's cost that depends on the step alone: ``w1·ρ + w2·f2 + w3·f3``;
    returns it, the height change and the horizontal length (m)."""
    hd = spacing if (d & 1) == 0 else spacing * math.sqrt(2.0)
    dz = heights[r1, c1] - heights[r, c]
    step = w_length * math.sqrt(hd * hd + dz * dz) + w_proximity * f2[r1, c1]
    if w_smoothness > 0.0:
        step += w_smoothness * smoothness(r, c, r1, c1, gr, gc, heights, spacing)
    return step, dz, hd


@njit(cache=True, inline="always")
def _free_step(blocked, r, c, d):
    """Whether the step from free node (r, c) in direction d lands on a free node without
    cutting a corner; returns the target (row, col) or (-1, -1)."""
    rows, cols = blocked.shape
    r1 = r + DR[d]
    c1 = c + DC[d]
    if r1 < 0 or r1 >= rows or c1 < 0 or c1 >= cols or blocked[r1, c1]:
        return -1, -1
    if d & 1 and (blocked[r1, c] or blocked[r, c1]):
        return -1, -1
    return r1, c1


@njit(cache=True)
def search_nodes(heights, blocked, f2, spacing, sr, sc, gr, gc, w_length, w_proximity,
                 w_smoothness, heuristic_weight):
    """A* with the node as state for F = w1·F1 + w2·F2 + w3·F3 (``f2`` unweighted per node).

    Returns ``(path (K, 2) int64, cost, expanded)``; an empty path and ``inf`` if unreachable.
    """
    rows, cols = heights.shape
    n = rows * cols
    g = np.full(n, np.inf)
    closed = np.zeros(n, np.uint8)
    came = np.full(n, -1, np.int8)
    scale = heuristic_weight * w_length
    heap = np.empty((1024, 3))
    start = sr * cols + sc
    goal = gr * cols + gc
    g[start] = 0.0
    size = _push(heap, 0, heuristic(sr, sc, gr, gc, heights, spacing, scale), 0.0, start)
    expanded = 0
    found = False
    while size > 0:
        gs, s, size = _pop(heap, size)
        if closed[s]:
            continue
        closed[s] = 1
        if s == goal:
            found = True
            break
        expanded += 1
        r = s // cols
        c = s - r * cols
        for d in range(8):
            r1, c1 = _free_step(blocked, r, c, d)
            if r1 < 0:
                continue
            s1 = r1 * cols + c1
            if closed[s1]:
                continue
            step, dz, hd = _step_cost(heights, f2, spacing, r, c, r1, c1, d, gr, gc, w_length,
                                      w_proximity, w_smoothness)
            g1 = gs + step
            if g1 < g[s1]:
                g[s1] = g1
                came[s1] = d
                if size == heap.shape[0]:
                    heap = _grow(heap)
                f1 = g1 + heuristic(r1, c1, gr, gc, heights, spacing, scale)
                size = _push(heap, size, f1, g1, s1)
    if not found:
        return np.empty((0, 2), np.int64), np.inf, expanded
    k = 1
    s = goal
    while s != start:
        d = came[s]
        s -= DR[d] * cols + DC[d]
        k += 1
    path = np.empty((k, 2), np.int64)
    s = goal
    for i in range(k - 1, -1, -1):
        path[i, 0] = s // cols
        path[i, 1] = s % cols
        if i > 0:
            d = came[s]
            s -= DR[d] * cols + DC[d]
    return path, g[goal], expanded


@njit(cache=True)
def search_states(heights, blocked, f2, spacing, sr, sc, gr, gc, w_length, w_proximity,
                  w_smoothness, w_steering, w_slope, penalty, turn_violates, slope_lo,
                  slope_hi, heuristic_weight, prune):
    """A* over (node, incoming direction, turn-violated, slope-violated) for the full F.

    ``turn_violates[m]`` says whether a heading change of ``m·45°`` (m = 0…4) is a sharp
    turn; a step is steep when ``atan(Δz/horizontal) ∉ [slope_lo, slope_hi]`` (rad).
    ``prune`` drops a popped state when another state at its node, with every violation flag
    of it set, is cheaper by at least the most its next turn could cost extra (0 for the same
    direction, ``w4`` once the turn charge is paid, else ``w4·(S + 1)``) — exact.
    Returns ``(path (K, 2) int64, cost, expanded)``; an empty path and ``inf`` if unreachable.
    """
    rows, cols = heights.shape
    n = rows * cols * SUBSTATES
    g = np.full(n, np.inf)
    closed = np.zeros(n, np.uint8)
    came_dir = np.full(n, -1, np.int8)
    came_sub = np.full(n, -1, np.int8)
    scale = heuristic_weight * w_length
    track_dir = w_steering > 0.0
    heap = np.empty((1024, 3))
    start = (sr * cols + sc) * SUBSTATES + NO_DIR * 4
    g[start] = 0.0
    size = _push(heap, 0, heuristic(sr, sc, gr, gc, heights, spacing, scale), 0.0, start)
    expanded = 0
    goal_state = -1
    while size > 0:
        gs, s, size = _pop(heap, size)
        if closed[s]:
            continue
        closed[s] = 1
        node = s // SUBSTATES
        sub = s - node * SUBSTATES
        r = node // cols
        c = node - r * cols
        if r == gr and c == gc:
            goal_state = s
            break
        d0 = sub >> 2
        t0 = (sub >> 1) & 1
        v0 = sub & 1
        if prune:
            dominated = False
            base = node * SUBSTATES
            for other in range(SUBSTATES):
                ga = g[base + other]
                if other == sub or ga == np.inf:
                    continue
                ta = (other >> 1) & 1
                if ta < t0 or (other & 1) < v0:
                    continue
                da = other >> 2
                if da == d0 or da == NO_DIR:
                    margin = 0.0
                elif ta:
                    margin = w_steering
                else:
                    margin = w_steering * (penalty + 1.0)
                if ga + margin <= gs:
                    dominated = True
                    break
            if dominated:
                continue
        expanded += 1
        for d in range(8):
            r1, c1 = _free_step(blocked, r, c, d)
            if r1 < 0:
                continue
            step, dz, hd = _step_cost(heights, f2, spacing, r, c, r1, c1, d, gr, gc, w_length,
                                      w_proximity, w_smoothness)
            t1 = t0
            if track_dir and d0 != NO_DIR:
                m = (d - d0) & 7
                if turn_violates[min(m, 8 - m)]:
                    step += w_steering * (1.0 if t0 else penalty + 1.0)
                    t1 = 1
            v1 = v0
            if w_slope > 0.0:
                beta = math.atan(dz / hd)
                if beta < slope_lo or beta > slope_hi:
                    step += w_slope * (1.0 if v0 else penalty + 1.0)
                    v1 = 1
            sub1 = ((d if track_dir else NO_DIR) << 2) | (t1 << 1) | v1
            s1 = (r1 * cols + c1) * SUBSTATES + sub1
            if closed[s1]:
                continue
            g1 = gs + step
            if g1 < g[s1]:
                g[s1] = g1
                came_dir[s1] = d
                came_sub[s1] = sub
                if size == heap.shape[0]:
                    heap = _grow(heap)
                f1 = g1 + heuristic(r1, c1, gr, gc, heights, spacing, scale)
                size = _push(heap, size, f1, g1, s1)
    if goal_state < 0:
        return np.empty((0, 2), np.int64), np.inf, expanded
    k = 1
    s = goal_state
    while s != start:
        node = s // SUBSTATES - (DR[came_dir[s]] * cols + DC[came_dir[s]])
        s = node * SUBSTATES + came_sub[s]
        k += 1
    path = np.empty((k, 2), np.int64)
    s = goal_state
    for i in range(k - 1, -1, -1):
        node = s // SUBSTATES
        path[i, 0] = node // cols
        path[i, 1] = node % cols
        if i > 0:
            node -= DR[came_dir[s]] * cols + DC[came_dir[s]]
            s = node * SUBSTATES + came_sub[s]
    return path, g[goal_state], expanded
