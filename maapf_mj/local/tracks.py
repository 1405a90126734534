"""The movers the robot has detected (:class:`TrackBank`): each one's latest observation, its
raw detections of the last ``recent`` s (at the rate the sensor saw them) and a bank of online
predictors, one per name in :data:`~maapf_mj.prediction.config.PREDICTOR_NAMES`.

The configured predictor drives the local map; the others run in shadow on the same
observations so that every prediction is visible and comparable.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maapf_mj.episode import Event
from maapf_mj.errors import PredictionError
from maapf_mj.prediction.config import PREDICTOR_NAMES, PredictionConfig
from maapf_mj.prediction.online import Observations
from maapf_mj.prediction.registry import predictor_from_config


@dataclass
class Track:
    """A detected mover: its latest observation, its recent detections and its predictors (which
    share its ``observations``)."""

    radius: float
    last_seen: float
    xy: np.ndarray
    observations: Observations
    predictors: dict[str, Any]
    seen: deque = field(default_factory=deque)
    """``(t, xy)`` of its detections within the bank's ``recent`` s of the latest one."""
    predictions: dict[str, Any] = field(default_factory=dict)
    """predictor → its latest :class:`~maapf_mj.prediction.online.Prediction`."""
    predicted_at: float = -math.inf
    answered: bool = False
    """A local plan has taken this detection into account."""


class TrackBank:
    """Detected movers by name, dropped ``timeout`` s after their last sighting; predictors
    seeded from ``seed`` and the order of detection."""

    def __init__(self, prediction: PredictionConfig, *, timeout: float, seed: int = 0,
                 recent: float = 0.0) -> None:
        self.prediction, self.timeout, self.seed, self.recent = prediction, timeout, seed, recent
        self.tracks: dict[str, Track] = {}
        self._n_tracked = 0
        self._latest: tuple[dict, dict] | None = None
        """What :meth:`latest` returned, until a prediction or a track changes."""
        self._velocities: dict[str, np.ndarray | None] = {}
        """What :meth:`velocity` returned per mover, until its detections change."""
        self._footprints: dict[str | None, dict[str, tuple[np.ndarray, float]]] = {}
        """What :meth:`footprints` returned per predictor, until an observation, a prediction or
        a dropped track changes them."""

    def observe(self, t: float, observations: Mapping[str, tuple[Any, float]],
                events: list[Event]) -> None:
        """Take this tick's observations ``name → (xy (2,), radius)``; appends ``detected``
        events for new movers and drops the tracks not seen for ``timeout`` s."""
        if observations:
            self._footprints = {}
        for name, (xy, radius) in observations.items():
            xy = np.asarray(xy, dtype=np.float64).reshape(2)
            track = self.tracks.get(name)
            if track is None:
                track = self.tracks[name] = Track(float(radius), t, xy, *self._predictors())
                events.append(Event(t, "detected", f"{name} detected at ({xy[0]:.2f}, {xy[1]:.2f})", name))
            track.last_seen, track.xy, track.radius = t, xy, float(radius)
            track.seen.append((t, xy))
            self._velocities.pop(name, None)
            while t - track.seen[0][0] > self.recent + 1e-9:
                track.seen.popleft()
            track.observations.observe(t, xy)  # once for all its predictors
        for name in [n for n, tr in self.tracks.items() if t - tr.last_seen > self.timeout]:
            del self.tracks[name]
            self._velocities.pop(name, None)
            self._latest, self._footprints = None, {}

    def velocity(self, name: str) -> np.ndarray | None:
        """m/s of mover ``name`` (2,): the least-squares slope of its detections of the last
        ``recent`` s (``None`` with fewer than two)."""
        if name in self._velocities:
            return self._velocities[name]
        seen = self.tracks[name].seen
        v = None
        if len(seen) >= 2:
            t = np.array([s[0] for s in seen])
            xy = np.array([s[1] for s in seen])
            n = len(t)  # the means as ndarray.mean computes them, without its wrapper
            t -= np.add.reduce(t) / n
            v = t @ (xy - np.add.reduce(xy, axis=0) / n) / (t @ t)
        self._velocities[name] = v
        return v

    def _predictors(self) -> tuple[Observations, dict[str, Any]]:
        """A new track's observations and its predictors, one per name, sharing them."""
        self._n_tracked += 1
        cfg = self.prediction
        obs = Observations(dt=cfg.dt, history=cfg.history)
        return obs, {name: predictor_from_config(cfg, name, seed=int(
            np.random.SeedSequence([self.seed, self._n_tracked, i]).generate_state(1)[0]),
            observations=obs) for i, name in enumerate(PREDICTOR_NAMES)}

    def predict(self) -> None:
        """Refresh the predictions of every track with an observation newer than one
        prediction step since its last prediction."""
        for track in self.tracks.values():
            if track.last_seen < track.predicted_at + self.prediction.dt - 1e-9:
                continue  # nothing new enough to refresh the prediction with
            preds = {}
            for name, p in track.predictors.items():
                try:
                    preds[name] = p.predict(self.prediction.horizon)
                except PredictionError:
                    pass  # too few observations yet
            if preds:
                track.predictions, track.predicted_at = preds, track.last_seen
                self._latest, self._footprints = None, {}

    def footprints(self, predictor: str | None) -> dict[str, tuple[np.ndarray, float]]:
        """Mover → (positions, radius) that the local map treats as static cylinders: where it
        was last seen, plus the predictions of ``predictor`` (falling back on ``cv``; ``None``:
        no predictions). The same dictionary, never changed, until an observation, a prediction
        or a dropped track."""
        if predictor in self._footprints:
            return self._footprints[predictor]
        out = {}
        for name, track in self.tracks.items():
            pos = [track.xy[None]]
            if predictor is not None:
                pred = track.predictions.get(predictor) or track.predictions.get("cv")
                if pred is not None:
                    pos.append(pred.positions)
            out[name] = (np.concatenate(pos), track.radius)
        self._footprints[predictor] = out
        return out

    def latest(self) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, dict[str, np.ndarray]]]:
        """(positions, times): predictor → mover → ``(H, 2)`` / ``(H,)`` of every track's latest
        predictions (every predictor has an entry, empty when it has predicted nothing). The
        same dictionaries, never changed, until a prediction is refreshed or a track dropped (an
        observer can tell by identity that nothing changed)."""
        if self._latest is not None:
            return self._latest
        positions: dict[str, dict[str, np.ndarray]] = {n: {} for n in PREDICTOR_NAMES}
        times: dict[str, dict[str, np.ndarray]] = {n: {} for n in PREDICTOR_NAMES}
        for mover, track in self.tracks.items():
            for name, pred in track.predictions.items():
                positions[name][mover] = pred.positions
                times[name][mover] = pred.times
        self._latest = positions, times
        return self._latest
