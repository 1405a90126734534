"""Trajectory prediction of moving obstacles: AR, Kalman, particle filter, constant velocity.

Online: ``make_predictor(name, dt=..., seed=...)`` → :class:`Predictor` (``observe``, ``predict``,
``reset``, ``n_observations``). Batch: ``predict_batch(name, histories (W, T, 2), horizon, dt)``
→ ``(W, H, 2)``. Both run the same model code; see ``docs/prediction.md``.
"""

import importlib

_HOME = {
    "PredictionConfig": "config",
    "Scores": "metrics", "ade": "metrics", "fde": "metrics", "mse": "metrics", "score": "metrics",
    "Prediction": "online", "Predictor": "online",
    "MODELS": "registry", "PREDICTORS": "registry", "BatchPrediction": "registry",
    "build_model": "registry", "make_predictor": "registry", "predict_batch": "registry",
    "predict_batch_full": "registry", "predictor_from_config": "registry",
    "WindowSet": "windows",
}
"""Public name → the module that defines it. Loaded on first use (PEP 562): the models pull in
filterpy and scipy.stats, which a scenario file (it only needs ``PredictionConfig``) should not pay for."""

__all__ = sorted(_HOME)


def __getattr__(name: str):
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_HOME[name]}"), name)
    globals()[name] = value
    return value
