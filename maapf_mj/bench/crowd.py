"""The ``crowd`` suite: real ETH/UCY pedestrian tracks replayed as the movers.

A scene is a time window of one recording (``ethucy/*.txt``: ``frame ped_id x y``, frames 0.4 s
apart). The map is the recording's extent (flat, no static obstacles); the robot crosses it
along its long axis. Each pedestrian near the robot's route becomes a mover replaying its
recorded track at the recorded times (:class:`~maapf_mj.motion.Replay`: the schema's
constant-speed ``waypoints`` motion would be off by metres for pedestrians who stop and go).
A pedestrian who enters the window late (or leaves early) walks in from (out to) outside the
scene along its first (last) direction at its mean speed, so nobody pops in or out.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from maapf_mj.bench.generate import (
    MAX_ATTEMPTS, Generated, _pt, check_feasible, episode_duration, generate,
)
from maapf_mj.errors import ScenarioError
from maapf_mj.motion import Mover, Replay
from maapf_mj.prediction.ethucy import read_timed_tracks
from maapf_mj.scenario import RobotConfig, parse_scenario

WALK_OFF = 60.0
"""s a pedestrian keeps walking after its track (or the window) ends."""


@dataclass(frozen=True, kw_only=True)
class CrowdSuiteParams:
    """One difficulty level of the ``crowd`` suite."""

    scenes: tuple[str, ...]
    """Recordings (file stems under ``ethucy/``) the windows are drawn from."""
    min_movers: int
    max_movers: int
    """The pedestrians passing closest to the robot's route, at most this many."""
    route_distance: float = 3.0
    """m: only pedestrians that come this close to the straight start–goal line are movers."""
    pedestrian_radius: float = 0.3
    spacing: float = 0.5
    time_factor: float = 2.5


CROWD_LEVELS: dict[str, CrowdSuiteParams] = {
    "easy": CrowdSuiteParams(scenes=("biwi_hotel",), min_movers=1, max_movers=4),
    "medium": CrowdSuiteParams(scenes=("biwi_eth", "crowds_zara01", "crowds_zara02"),
                               min_movers=3, max_movers=8),
    "hard": CrowdSuiteParams(scenes=("students001", "students003"), min_movers=8, max_movers=16),
}


@dataclass(frozen=True)
class Recording:
    """A pedestrian recording: gap-free track segments ``(times (T,), xy (T, 2))``, s and m."""

    name: str
    tracks: tuple[tuple[np.ndarray, np.ndarray], ...]
    lo: np.ndarray
    """(2,) lower corner of the scene (1st percentile of all positions)."""
    hi: np.ndarray


@functools.lru_cache(maxsize=8)
def load_recording(data: Path, scene: str) -> Recording:
    """``data``/ethucy/``scene``.txt as gap-free tracks (read by :mod:`maapf_mj.prediction.ethucy`)."""
    tracks = tuple((t, xy) for t, xy in read_timed_tracks(Path(data) / "ethucy" / f"{scene}.txt")
                   if len(t) >= 2)
    lo, hi = np.percentile(np.concatenate([xy for _, xy in tracks]), [1, 99], axis=0)
    return Recording(scene, tracks, lo, hi)


def replay_track(times: np.ndarray, xy: np.ndarray, t_end: float) -> Replay:
    """The motion replaying a track (times relative to the window start) on ``[0, t_end]``.

    Before its first sample the pedestrian walks in along its first direction of motion, and
    after its last it walks on along its last direction for :data:`WALK_OFF` s, both at the
    track's mean speed (recorded path length over recorded duration).
    """
    arc = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
    speed = arc / (times[-1] - times[0])
    ts, pts = [times], [xy]
    if times[0] > 0:
        ts.insert(0, np.array([0.0]))
        pts.insert(0, (xy[0] - _heading(xy[1] - xy[0], xy) * speed * times[0])[None])
    tail = max(t_end, times[-1]) + WALK_OFF - times[-1]
    ts.append(np.array([times[-1] + tail]))
    pts.append((xy[-1] + _heading(xy[-1] - xy[-2], xy) * speed * tail)[None])
    return Replay(times=tuple(np.concatenate(ts).tolist()),
                 points=tuple(map(tuple, np.concatenate(pts).tolist())))


def _heading(step: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Unit direction of ``step``, or of the whole track when the step is ~0."""
    for d in (step, xy[-1] - xy[0]):
        n = float(np.linalg.norm(d))
        if n > 1e-6:
            return d / n
    return np.array([1.0, 0.0])


def _route_distance(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    s = np.clip((xy - a) @ ab / (ab @ ab), 0.0, 1.0)
    return float(np.linalg.norm(xy - (a + s[:, None] * ab), axis=1).min())


def crowd_scenario(seed: int, params: CrowdSuiteParams, data: Path, *, name: str = "crowd",
                   max_attempts: int = MAX_ATTEMPTS) -> Generated:
    """A window of a recording with the robot crossing the scene among its pedestrians."""
    recs = [load_recording(Path(data), s) for s in params.scenes]
    label = f"{name}-{seed}"
    robot = RobotConfig()

    def attempt(rng: np.random.Generator, k: int):
        rec = recs[int(rng.integers(len(recs)))]
        size = rec.hi - rec.lo
        cols, rows = (np.ceil(size / params.spacing).astype(int) + 1)
        ext = np.array([(cols - 1), (rows - 1)]) * params.spacing
        axis = int(ext[1] > ext[0])  # cross along the long side
        other = 1 - axis
        start, goal = np.empty(2), np.empty(2)
        start[axis], goal[axis] = 1.0, ext[axis] - 1.0
        start[other], goal[other] = rng.uniform(0.2, 0.8, 2) * ext[other]
        if rng.integers(2):
            start, goal = goal, start
        length = math.dist(start, goal)
        duration = episode_duration(length, robot.cruise_speed, params.time_factor)
        t_all = np.concatenate([t for t, _ in rec.tracks])
        t0 = float(rng.uniform(t_all.min(), max(t_all.min(), t_all.max() - duration)))
        candidates = []
        for times, xy in rec.tracks:
            inside = (times >= t0) & (times <= t0 + duration)
            if inside.sum() < 2:
                continue
            local = xy[inside] - rec.lo
            d = _route_distance(local, start, goal)
            if d <= params.route_distance:
                candidates.append((d, times[inside] - t0, local))
        where = f"{label}.{k} ({rec.name} from t = {t0:.1f} s)"
        if len(candidates) < params.min_movers:
            raise ScenarioError(f"{where}: {len(candidates)} pedestrians near the route, "
                                f"need ≥ {params.min_movers}")
        candidates.sort(key=lambda c: c[0])
        movers = tuple(Mover(f"ped{i}", params.pedestrian_radius, replay_track(times, xy, duration))
                       for i, (_, times, xy) in enumerate(candidates[:params.max_movers]))
        raw: dict[str, Any] = {
            "name": f"{label}.{k}", "description": where, "start": _pt(start), "goal": _pt(goal),
            "map": {"rows": int(rows), "cols": int(cols), "spacing": params.spacing},
            "sim": {"duration": duration},
        }
        scenario = parse_scenario(raw).with_overrides(movers=movers)
        ref = check_feasible(scenario, min_distance=0.6 * ext[axis])
        return scenario, ref, {"recording": rec.name, "t0": round(t0, 2)}

    return generate(label, seed, attempt, max_attempts)
