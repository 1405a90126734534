"""The predictor comparison: every predictor on every window set, scored, with the tracks kept
(observed, true, predicted) so that tables, figures and loggers all read the same result."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.prediction.metrics import Scores, score
from maapf_mj.prediction.registry import PREDICTORS, make_predictor, predict_batch_full
from maapf_mj.prediction.windows import WindowSet


@dataclass(frozen=True)
class Evaluation:
    """One window set scored by several predictors.

    ``predictions`` maps predictor name → ``(W, H, 2)`` positions, ``scores`` → :class:`Scores`.
    """

    windows: WindowSet
    predictions: Mapping[str, np.ndarray]
    scores: Mapping[str, Scores]

    def rows(self) -> list[dict]:
        """One dict per predictor: ``dataset``, ``predictor`` and the scores (the JSON form)."""
        return [{"dataset": self.windows.name, "predictor": name, **s.as_dict()}
                for name, s in self.scores.items()]


def online_time(name: str, windows: WindowSet, config: PredictionConfig, seed: int,
                sample: int) -> float:
    """Mean seconds per :meth:`Predictor.predict` call, feeding the first ``sample`` windows'
    observations one at a time with their timestamps (NaN if ``sample`` is 0)."""
    count = min(sample, windows.n_windows)
    if count == 0:
        return float("nan")
    predictor = make_predictor(name, dt=windows.dt, seed=seed,
                               history=windows.observed.shape[1], **config.model_params(name))
    elapsed = 0.0
    for track in windows.observed[:count]:
        predictor.reset()
        for i, xy in enumerate(track):
            predictor.observe(i * windows.dt, xy)
        start = time.perf_counter()
        predictor.predict(windows.horizon)
        elapsed += time.perf_counter() - start
    return elapsed / count


def evaluate(windows: WindowSet, predictors: Sequence[str] = PREDICTORS, *,
             config: PredictionConfig = PredictionConfig(), seed: int = 0,
             online_sample: int = 50) -> Evaluation:
    """Batch-predict every window with each predictor (parameters from ``config``), score it
    against the true futures and time it, batch and online (``online_sample`` windows)."""
    predictions, scores = {}, {}
    for name in predictors:
        start = time.perf_counter()
        positions = predict_batch_full(name, windows.observed, windows.horizon, windows.dt,
                                       seed, **config.model_params(name)).positions
        per_window = (time.perf_counter() - start) / max(windows.n_windows, 1)
        predictions[name] = positions
        scores[name] = score(positions, windows.future, per_window,
                             online_time(name, windows, config, seed, online_sample))
    return Evaluation(windows, predictions, scores)
