"""The predictor registry: build a predictor by name, online (:func:`make_predictor`) or batch
(:func:`predict_batch`). Both run the same model code (see :mod:`~maapf_mj.prediction.online`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from maapf_mj.errors import PredictionError
from maapf_mj.prediction.ar import Autoregressive
from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.prediction.cv import ConstantVelocity
from maapf_mj.prediction.history import check_dt, check_histories
from maapf_mj.prediction.kalman import Kalman
from maapf_mj.prediction.online import Observations, Predictor
from maapf_mj.prediction.particle import ParticleFilter

MODELS: dict[str, type] = {
    "ar": Autoregressive,
    "kf": Kalman,
    "pf": ParticleFilter,
    "cv": ConstantVelocity,
}
"""Predictor name → model class (keyword-only frozen dataclass of its parameters)."""

PREDICTORS: tuple[str, ...] = tuple(MODELS)


def build_model(name: str, **params):
    """The model ``name`` with ``params``; unknown names or parameters are a PredictionError."""
    try:
        cls = MODELS[name]
    except (KeyError, TypeError):
        raise PredictionError(f"unknown predictor {name!r} (choose from "
                              f"{', '.join(PREDICTORS)})") from None
    allowed = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise PredictionError(f"unknown parameter {unknown[0]!r} for predictor {name!r} "
                              f"(accepted: {', '.join(allowed) or 'none'})")
    return cls(**params)


@dataclass(frozen=True)
class BatchPrediction:
    """``positions`` ``(W, H, 2)`` m and ``cov`` ``(W, H, 2, 2)`` m² or ``None``."""

    positions: np.ndarray
    cov: np.ndarray | None


def predict_batch_full(name: str, histories: np.ndarray, horizon: int, dt: float,
                       seed: int = 0, **params) -> BatchPrediction:
    """As :func:`predict_batch`, also returning the covariance of the filters."""
    model = build_model(name, **params)
    hist = check_histories(histories, horizon)
    positions, cov = model.predict(hist, horizon, check_dt(dt), np.random.default_rng(seed))
    return BatchPrediction(positions=positions, cov=cov)


def predict_batch(name: str, histories: np.ndarray, horizon: int, dt: float,
                  seed: int = 0, **params) -> np.ndarray:
    """Predict ``horizon`` steps for each of ``W`` histories ``(W, T, 2)`` (m, ``dt`` s apart,
    oldest first) → ``(W, H, 2)``. ``params`` are the model's (e.g. ``order=3`` for ``ar``)."""
    return predict_batch_full(name, histories, horizon, dt, seed, **params).positions


def make_predictor(name: str, *, dt: float, seed: int = 0, history: int = 16,
                   observations: Observations | None = None, **params) -> Predictor:
    """An online predictor for one obstacle; ``history`` is the most grid points it keeps;
    ``observations``: shared with other predictors of the obstacle (:class:`Predictor`)."""
    return Predictor(build_model(name, **params), dt=dt, seed=seed, history=history,
                     observations=observations)


def predictor_from_config(config: PredictionConfig, name: str | None = None,
                          seed: int = 0, observations: Observations | None = None) -> Predictor:
    """The online predictor a scenario's ``[prediction]`` section describes (``name``
    overrides ``config.predictor``; ``observations`` as in :func:`make_predictor`)."""
    name = name or config.predictor
    return make_predictor(name, dt=config.dt, seed=seed, history=config.history,
                          observations=observations, **config.model_params(name))
