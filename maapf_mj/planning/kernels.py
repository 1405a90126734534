"""The A* search kernels, compiled with numba (``cache=True``: compiled once per machine).

Two kernels of one algorithm (``docs/spec.md`` §2), 8-connected, no corner cutting:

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

Directions and canonical state ids: :mod:`maapf_mj.planning.moves`.

Written for speed (``benchmarks/bench_astar.py``, ``docs/planning.md`` § Speed): each kernel's
search loop is a function of its own (:func:`_node_loop`, :func:`_state_loop`) that returns when
the heap may overflow, so that no array is reassigned inside it; the helpers inlined into it pass
no array on to another helper. Either would otherwise make numba count references (two atomic
calls) on every neighbour or pop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from maapf_mj.planning.moves import DC, DR, NO_DIR, SQRT2M1


@njit(cache=True, inline="always")
def heuristic(r, c, gr, gc, dz, spacing, scale, flat):
    """``scale · max(octile distance, 3D distance)`` to the goal (m), ``dz`` the height above
    the goal's: consistent for F1 on an 8-connected grid (each step is at least as long
    horizontally as its octile drop, and at least its 3D chord). ``flat``: every height is equal."""
    dr = abs(r - gr)
    dc = abs(c - gc)
    octile = (max(dr, dc) + SQRT2M1 * min(dr, dc)) * spacing
    if flat:
        # In the plane the octile distance is the larger: equal when dr·dc = 0, else longer
        # by a relative ≥ 0.4/max(dr, dc), far beyond rounding; so max() would return it.
        return scale * octile
    eu = math.sqrt((dr * spacing) ** 2 + (dc * spacing) ** 2 + dz * dz)
    return scale * max(octile, eu)


@njit(cache=True, inline="always")
def smoothness(r0, c0, r1, c1, gr, gc, az, bz, spacing):
    """``f3`` of the step (r0, c0) → (r1, c1), whose ends are ``az`` and ``bz`` above the goal:
    its angle at the goal over π (eqs. 7–8), 0 when the step ends at the goal."""
    if r1 == gr and c1 == gc:
        return 0.0
    ax = (c0 - gc) * spacing
    ay = (r0 - gr) * spacing
    bx = (c1 - gc) * spacing
    by = (r1 - gr) * spacing
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    # atan2(|a × b|, a · b): the arccos of eq. 8, accurate also for nearly collinear steps.
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) / math.pi


@njit(cache=True, inline="always")
def _step_cost(r, c, r1, c1, d, z0, z1, zg, f2_1, gr, gc, spacing, w_length, w_proximity,
               w_smoothness, flat):
    """The part of a step's cost that depends on the step alone: ``w1·ρ + w2·f2 + w3·f3``
    (``z0``, ``z1`` the heights of its ends, ``zg`` the goal's, ``f2_1`` the target's f2);
    returns it, the height change and the horizontal length (m)."""
    hd = spacing if (d & 1) == 0 else spacing * math.sqrt(2.0)
    dz = z1 - z0
    # On a flat map sqrt(hd·hd) rounds back to hd exactly (IEEE 754): the same step.
    step = w_length * (hd if flat else math.sqrt(hd * hd + dz * dz))
    if w_proximity > 0.0:
        step += w_proximity * f2_1
    if w_smoothness > 0.0:
        step += w_smoothness * smoothness(r, c, r1, c1, gr, gc, z0 - zg, z1 - zg, spacing)
    return step, dz, hd


# The open list: a binary heap of rows (f, g, state id) in one (capacity, 3) array, ordered by
# smaller f, then larger g, then smaller id. The search loops return before a pop when fewer than
# 8 rows are free; the kernel then grows the heap and calls the loop again. _sift_up and _pop are
# inlined into the loops and compare scalars (_precedes): a helper handed the heap inside an
# inlined _pop made numba count references (two atomic calls) on every pop. Rows are indexed
# with uint64, so that numba omits the wraparound of negative indices (see _node_loop).
#
# The state kernel's heap is lazy: a state reached again more cheaply gets one more entry, and
# the entries it leaves behind are popped later and skipped. The node kernel's keeps one entry
# per open node and its row (`pos`), and moves that entry up when the key decreases. Either way
# the states are expanded in the same order: the order is total (no two entries of one node share
# g), so any heap pops the entries in key order, and a node is expanded at the first of its keys,
# with that key's g. The node kernel therefore keeps the entry when the new key does not come
# first, which happens when a smaller g rounds to the same f (larger g first): the lazy heap
# would pop the older entry first, expand the node with its g and skip the new one.


@njit(cache=True, inline="always")
def _precedes(f, g, s, f1, g1, s1):
    """Whether the entry ``(f, g, s)`` comes before ``(f1, g1, s1)``."""
    return f < f1 or (f == f1 and (g > g1 or (g == g1 and s < s1)))


@njit(cache=True, inline="always")
def _precedes_flat(f, g, s, f1, g1, s1):
    """:func:`_precedes` written with ``&`` and ``|``, for LLVM to compute without a branch (no
    NaN among them: the same result)."""
    return (f < f1) | ((f == f1) & ((g > g1) | ((g == g1) & (s < s1))))


@njit(cache=True, inline="always")
def _place(heap, i, f, g, s, pos):
    """Write the entry ``(f, g, s)`` into row ``i``; with ``pos`` (not None), record the row."""
    ui = np.uint64(i)
    heap[ui, 0] = f
    heap[ui, 1] = g
    heap[ui, 2] = s
    if pos is not None:
        pos[np.uint64(s)] = i


@njit(cache=True, inline="always")
def _sift_up(heap, i, f, g, s, pos):
    """Place the entry ``(f, g, s)`` at row ``i`` (the first free one, or the row of the entry
    it replaces, which it precedes) or above; with ``pos`` (not None), record in it the row of
    each entry placed."""
    while i > 0:
        parent = (i - 1) >> 1
        up, ui = np.uint64(parent), np.uint64(i)
        if _precedes(heap[up, 0], heap[up, 1], heap[up, 2], f, g, s):
            break
        _place(heap, i, heap[up, 0], heap[up, 1], heap[up, 2], pos)
        i = parent
    _place(heap, i, f, g, s, pos)


@njit(cache=True, inline="always")
def _pop(heap, size, pos):
    """Remove the first entry; returns its g, its state id and the new size (``pos``: as for
    :func:`_sift_up`)."""
    g_top = heap[0, 1]
    s_top = np.int64(heap[0, 2])
    size -= 1
    last = np.uint64(size)
    f = heap[last, 0]
    g = heap[last, 1]
    s = heap[last, 2]
    i = 0
    child = 1
    while child < size:
        uc, ur = np.uint64(child), np.uint64(child + 1)
        if pos is not None:
            # The node kernel's heap (open nodes only) is small and stays in the L1 cache: the
            # branch on which child comes first, mispredicted half the time, costs more than the
            # wait for the comparison before the next load. (The state kernel's lazy heap is
            # larger: there the branch, speculated past, hides its loads.)
            if child + 1 < size:
                child += _precedes_flat(heap[ur, 0], heap[ur, 1], heap[ur, 2], heap[uc, 0],
                                        heap[uc, 1], heap[uc, 2])
                uc = np.uint64(child)
            cf = heap[uc, 0]
            cg = heap[uc, 1]
            cs = heap[uc, 2]
        else:
            cf = heap[uc, 0]
            cg = heap[uc, 1]
            cs = heap[uc, 2]
            if child + 1 < size and _precedes(heap[ur, 0], heap[ur, 1], heap[ur, 2], cf, cg, cs):
                child += 1
                uc = ur
                cf = heap[uc, 0]
                cg = heap[uc, 1]
                cs = heap[uc, 2]
        if _precedes(cf, cg, cs, f, g, s):
            _place(heap, i, cf, cg, cs, pos)
            i = child
            child = 2 * i + 1
        else:
            child = size
    _place(heap, i, f, g, s, pos)  # (the heap empty: its row 0, outside the heap, harmless)
    return g_top, s_top, size


@njit(cache=True)
def _grow(heap):
    return np.concatenate((heap, np.empty_like(heap)))


def move_masks(blocked: np.ndarray) -> np.ndarray:
    """Per node, bit ``d`` set when the step in direction ``d`` stays on the map, lands on a free
    node and cuts no corner (a diagonal needs both orthogonal neighbours free); 0 at blocked
    nodes. Computed once per map, so the search tests one bit per neighbour."""
    rows, cols = blocked.shape
    free = np.zeros((rows + 2, cols + 2), dtype=bool)
    free[1:-1, 1:-1] = ~blocked
    masks = np.zeros((rows, cols), dtype=np.uint8)
    for d in range(8):
        dr, dc = int(DR[d]), int(DC[d])
        ok = free[1 + dr:rows + 1 + dr, 1 + dc:cols + 1 + dc].copy()
        if dr and dc:
            ok &= free[1 + dr:rows + 1 + dr, 1:cols + 1] & free[1:rows + 1, 1 + dc:cols + 1 + dc]
        masks |= (ok & ~blocked).astype(np.uint8) << d
    return masks


# Per-state bookkeeping: g (float64) and one info byte, both zero-filled by the caller (on fresh
# pages: the ones the search never touches cost neither time nor memory). Info 0 is "not
# reached"; otherwise its low 7 bits are how to step back to the parent (plus 1; START for the
# start) and bit 7 is "closed".
CLOSED = 0x80
START = 0x7F


@njit(cache=True)
def search_nodes(heights, masks, f2, spacing, sr, sc, gr, gc, w_length, w_proximity,
                 w_smoothness, heuristic_weight, flat, g, info):
    """A* with the node as state for F = w1·F1 + w2·F2 + w3·F3 (``f2`` unweighted per node).

    ``masks``: :func:`move_masks`; ``flat``: every height is equal; ``g`` (float64) and ``info``
    (uint8) are zero-filled arrays of one entry per node (info: the incoming direction plus 1).
    The open nodes' heap rows are kept in an array of its own (4 bytes per node, not filled:
    only an open node's row is read). Returns ``(path (K, 2) int64, cost, expanded)``; an empty
    path and ``inf`` if unreachable.
    """
    rows, cols = heights.shape
    scale = heuristic_weight * w_length
    start = sr * cols + sc
    goal = gr * cols + gc
    info[start] = START
    heap = np.empty((1024, 3))
    pos = np.empty(rows * cols, np.uint32)
    h0 = heuristic(sr, sc, gr, gc, heights[sr, sc] - heights[gr, gc], spacing, scale, flat)
    _sift_up(heap, 0, h0, 0.0, start, pos)
    size = 1
    expanded = 0
    # F1 alone on a flat map (traditional A*): the loop compiled for heights and f2 None.
    plain = flat and w_proximity == 0.0 and w_smoothness == 0.0
    while True:
        if plain:
            size, expanded, found = _node_loop(heap, size, expanded, None, masks, None, spacing,
                                               gr, gc, w_length, w_proximity, w_smoothness, scale,
                                               flat, g, info, pos)
        else:
            size, expanded, found = _node_loop(heap, size, expanded, heights, masks, f2, spacing,
                                               gr, gc, w_length, w_proximity, w_smoothness, scale,
                                               flat, g, info, pos)
        if found or size == 0:
            break
        heap = _grow(heap)
    if not found:
        return np.empty((0, 2), np.int64), np.inf, expanded
    k = 1
    s = goal
    while s != start:
        d = (info[s] & ~CLOSED) - 1
        s -= DR[d] * cols + DC[d]
        k += 1
    path = np.empty((k, 2), np.int64)
    s = goal
    for i in range(k - 1, -1, -1):
        path[i, 0] = s // cols
        path[i, 1] = s % cols
        if i > 0:
            d = (info[s] & ~CLOSED) - 1
            s -= DR[d] * cols + DC[d]
    return path, g[goal], expanded


@njit(cache=True)
def _node_loop(heap, size, expanded, heights, masks, f2, spacing, gr, gc, w_length, w_proximity,
               w_smoothness, scale, flat, g, info, pos):
    """:func:`search_nodes`'s loop until the goal is popped, the heap is empty or may overflow;
    returns ``(size, expanded, goal popped)``.

    ``heights`` and ``f2`` None: F1 alone on a flat map, a specialization of its own in which
    numba and LLVM drop the height, f2 and angle terms (their loads, branches and the registers
    they kept), as a hand-written octile A* has none. Arrays are indexed with ``uint64``: numba
    then omits the wraparound of negative indices (a sign test and an add per index)."""
    cols = masks.shape[1]
    goal = gr * cols + gc
    plain = heights is None
    if plain:  # constants for LLVM to fold
        flat = True
        w_proximity = 0.0
        w_smoothness = 0.0
    zg = 0.0 if plain else heights[gr, gc]
    capacity = heap.shape[0]
    ucols = np.uint64(cols)
    while size > 0:
        if size + 8 > capacity:
            return size, expanded, False
        gs, s, size = _pop(heap, size, pos)
        u = np.uint64(s)
        info[u] |= CLOSED
        if s == goal:
            return size, expanded, True
        expanded += 1
        ur = u // ucols
        uc = u - ur * ucols
        r, c = np.int64(ur), np.int64(uc)
        z0 = 0.0 if plain or flat else heights[ur, uc]
        m = masks[ur, uc]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            r1 = r + DR[d]
            c1 = c + DC[d]
            s1 = r1 * cols + c1
            u1, ur1, uc1 = np.uint64(s1), np.uint64(r1), np.uint64(c1)
            i1 = info[u1]
            if i1 & CLOSED:
                continue
            z1 = 0.0 if plain or flat else heights[ur1, uc1]
            f2_1 = f2[ur1, uc1] if f2 is not None and w_proximity > 0.0 else 0.0
            step, dz, hd = _step_cost(r, c, r1, c1, d, z0, z1, zg, f2_1, gr, gc, spacing, w_length,
                                      w_proximity, w_smoothness, flat)
            g1 = gs + step
            if i1 == 0 or g1 < g[u1]:
                g[u1] = g1
                info[u1] = d + 1
                f1 = g1 + heuristic(r1, c1, gr, gc, z1 - zg, spacing, scale, flat)
                if i1 == 0:
                    _sift_up(heap, size, f1, g1, s1, pos)
                    size += 1
                else:
                    i = pos[u1]
                    if _precedes(f1, g1, s1, heap[i, 0], heap[i, 1], heap[i, 2]):
                        _sift_up(heap, np.int64(i), f1, g1, s1, pos)
    return size, expanded, False


def state_layout(w_steering: float, w_slope: float) -> tuple[int, int]:
    """``(tb, vb)`` of :func:`search_states`'s state ids: the bits of a state's id are
    (node, direction: 3 bits, turn flag: ``tb`` bits, slope flag: ``vb`` bits), high to low. The
    direction and its turn flag are tracked only when ``w_steering > 0`` (then the
    direction-less start state has one more id after all nodes'), the slope flag only when
    ``w_slope > 0``. This orders the states as the canonical ids of
    :mod:`maapf_mj.planning.moves`, so heap ties break alike.

    The state arrays hold a state at another index, :func:`_slot`: its flags first, then its
    node, then its direction, so that each combination of flags has a plane of its own
    (``rows·cols·8`` states, or ``rows·cols`` untracked) and a plane the search never enters
    (no sharp turn yet, or no steep step on gentle terrain) maps no page. The start's slot is
    the last, as its id is."""
    return int(w_steering > 0.0), int(w_slope > 0.0)


@njit(cache=True, inline="always")
def _slot(node, d, flags, nodes, db):
    """The index in the state arrays of the state at ``node`` (of ``nodes``) with incoming
    direction ``d`` (0 untracked; ``db`` = 3 direction bits, or 0) and flags ``(t << vb) + v``."""
    return ((flags * nodes + node) << db) + d


@njit(cache=True, inline="always")
def _slot_of(s, start, start_slot, nodes, tb, vb):
    """The array index of the state whose id is ``s`` (see :func:`state_layout`)."""
    if s == start:
        return start_slot
    fb = tb + vb
    shift = 3 * tb + fb
    sub = s & ((1 << shift) - 1)
    return _slot(s >> shift, sub >> fb, sub & ((1 << fb) - 1), nodes, 3 * tb)


@njit(cache=True)
def search_states(heights, masks, f2, spacing, sr, sc, gr, gc, w_length, w_proximity,
                  w_smoothness, w_steering, w_slope, penalty, turn_violates, slope_lo,
                  slope_hi, heuristic_weight, prune, flat, tb, vb, g, info):
    """A* over (node, incoming direction, turn-violated, slope-violated) for the full F.

    ``turn_violates[m]`` says whether a heading change of ``m·45°`` (m = 0…4) is a sharp
    turn; a step is steep when ``atan(Δz/horizontal) ∉ [slope_lo, slope_hi]`` (rad).
    ``prune`` drops a popped state when another state at its node, with every violation flag
    of it set, is cheaper by at least the most its next turn could cost extra (0 for the same
    direction, ``w4`` once the turn charge is paid, else ``w4·(S + 1)``) — exact.
    ``masks``, ``flat``: as for :func:`search_nodes`; ``tb``, ``vb``: the layout of
    :func:`state_layout`; ``g`` and ``info`` are zero-filled arrays of ``rows·cols·2**(4·tb + vb)``
    states (+ 1 when the direction is tracked), indexed by :func:`_slot`.
    Returns ``(path (K, 2) int64, cost, expanded)``; an empty path and ``inf`` if unreachable.
    """
    rows, cols = heights.shape
    nodes = rows * cols
    shift = 4 * tb + vb
    scale = heuristic_weight * w_length
    start_node = sr * cols + sc
    start = nodes << shift if tb else start_node << shift
    start_slot = nodes << shift if tb else start_node
    info[start_slot] = START
    heap = np.empty((1024, 3))
    h0 = heuristic(sr, sc, gr, gc, heights[sr, sc] - heights[gr, gc], spacing, scale, flat)
    _sift_up(heap, 0, h0, 0.0, start, None)
    size = 1
    expanded = 0
    while True:
        size, expanded, goal_state = _state_loop(
            heap, size, expanded, heights, masks, f2, spacing, start_node, start, start_slot, gr,
            gc, w_length, w_proximity, w_smoothness, w_steering, w_slope, penalty, turn_violates,
            slope_lo, slope_hi, scale, prune, flat, tb, vb, g, info)
        if goal_state >= 0 or size == 0:
            break
        heap = _grow(heap)
    if goal_state < 0:
        return np.empty((0, 2), np.int64), np.inf, expanded
    k = 1
    s = goal_state
    while s != start:
        s = _parent(s, info[_slot_of(s, start, start_slot, nodes, tb, vb)], start, tb, vb, cols)
        k += 1
    path = np.empty((k, 2), np.int64)
    s = goal_state
    for i in range(k - 1, -1, -1):
        node = start_node if s == start else s >> shift
        path[i, 0] = node // cols
        path[i, 1] = node % cols
        if i > 0:
            s = _parent(s, info[_slot_of(s, start, start_slot, nodes, tb, vb)], start, tb, vb, cols)
    return path, g[_slot_of(goal_state, start, start_slot, nodes, tb, vb)], expanded


@njit(cache=True)
def _state_loop(heap, size, expanded, heights, masks, f2, spacing, start_node, start, start_slot,
                gr, gc, w_length, w_proximity, w_smoothness, w_steering, w_slope, penalty,
                turn_violates, slope_lo, slope_hi, scale, prune, flat, tb, vb, g, info):
    """:func:`search_states`'s loop until a goal state is popped, the heap is empty or may
    overflow; returns ``(size, expanded, goal state or -1)``. Arrays are indexed with ``uint64``,
    as in :func:`_node_loop`."""
    rows, cols = heights.shape
    nodes = rows * cols
    track_dir = tb == 1
    fb = tb + vb  # flag bits
    db = 3 * tb  # direction bits
    shift = db + fb
    low = (1 << shift) - 1
    zg = heights[gr, gc]
    turn_once = w_steering * (penalty + 1.0)
    capacity = heap.shape[0]
    ucols = np.uint64(cols)
    while size > 0:
        if size + 8 > capacity:
            return size, expanded, -1
        gs, s, size = _pop(heap, size, None)
        i = np.uint64(_slot_of(s, start, start_slot, nodes, tb, vb))
        if info[i] & CLOSED:
            continue
        info[i] |= CLOSED
        if track_dir and s == start:
            node, d0, t0, v0 = start_node, NO_DIR, 0, 0
        else:
            node = s >> shift
            sub = s & low
            v0 = sub & vb
            t0 = (sub >> vb) & tb
            d0 = sub >> fb if track_dir else NO_DIR
        ur = np.uint64(node) // ucols
        uc = np.uint64(node) - ur * ucols
        r, c = np.int64(ur), np.int64(uc)
        if r == gr and c == gc:
            return size, expanded, s
        if prune:
            dominated = False
            if track_dir and node == start_node and s != start and t0 == 0 and v0 == 0:
                dominated = g[np.uint64(start_slot)] <= gs
            for da in range(8 if track_dir else 1):
                if dominated:
                    break
                for ta in range(t0, tb + 1):
                    for va in range(v0, vb + 1):
                        other = np.uint64(_slot(node, da, (ta << vb) + va, nodes, db))
                        if other == i or info[other] == 0:
                            continue
                        if not track_dir or da == d0:
                            margin = 0.0
                        elif ta:
                            margin = w_steering
                        else:
                            margin = turn_once
                        if g[other] + margin <= gs:
                            dominated = True
            if dominated:
                continue
        expanded += 1
        z0 = 0.0 if flat else heights[ur, uc]
        m = masks[ur, uc]
        for d in range(8):
            if not (m >> d) & 1:
                continue
            r1 = r + DR[d]
            c1 = c + DC[d]
            ur1, uc1 = np.uint64(r1), np.uint64(c1)
            z1 = 0.0 if flat else heights[ur1, uc1]
            step, dz, hd = _step_cost(r, c, r1, c1, d, z0, z1, zg, f2[ur1, uc1] if w_proximity > 0.0
                                      else 0.0, gr, gc, spacing, w_length, w_proximity,
                                      w_smoothness, flat)
            t1 = t0
            if track_dir and d0 != NO_DIR:
                turn = (d - d0) & 7
                if turn_violates[np.uint64(min(turn, 8 - turn))]:
                    step += w_steering * (1.0 if t0 else penalty + 1.0)
                    t1 = 1
            v1 = v0
            if w_slope > 0.0:
                beta = math.atan(dz / hd)
                if beta < slope_lo or beta > slope_hi:
                    step += w_slope * (1.0 if v0 else penalty + 1.0)
                    v1 = 1
            node1 = r1 * cols + c1
            d1 = d if track_dir else 0
            s1 = (node1 << shift) + (d1 << fb) + (t1 << vb) + v1
            j = np.uint64(_slot(node1, d1, (t1 << vb) + v1, nodes, db))
            i1 = info[j]
            if i1 & CLOSED:
                continue
            g1 = gs + step
            if i1 == 0 or g1 < g[j]:
                g[j] = g1
                # how to step back: the parent's (direction, flags), and the step when untracked
                info[j] = 1 + (((d0 * 2 + t0) * 2 + v0) if track_dir else d * 2 + v0)
                f1 = g1 + heuristic(r1, c1, gr, gc, z1 - zg, spacing, scale, flat)
                _sift_up(heap, size, f1, g1, s1, None)
                size += 1
    return size, expanded, -1


@njit(cache=True, inline="always")
def _parent(s, code, start, tb, vb, cols):
    """The parent state of reached state ``s`` (not the start) from its info byte."""
    code = (code & ~CLOSED) - 1
    fb = tb + vb
    shift = 3 * tb + fb
    if tb:
        d = (s & ((1 << shift) - 1)) >> fb
        d0, t0, v0 = code >> 2, (code >> 1) & 1, code & 1
        if d0 == NO_DIR:
            return start
    else:
        d, d0, t0, v0 = code >> 1, 0, 0, code & 1
    node = (s >> shift) - (DR[d] * cols + DC[d])
    return (node << shift) + (d0 << fb) + (t0 << vb) + v0
