"""Trajectory prediction of moving obstacles: AR, Kalman, particle filter, constant velocity.

Online: ``make_predictor(name, dt=..., seed=...)`` → :class:`Predictor` (``observe``, ``predict``,
``reset``, ``n_observations``). Batch: ``predict_batch(name, histories (W, T, 2), horizon, dt)``
→ ``(W, H, 2)``. Both run the same model code; see ``docs/prediction.md``.
"""

from maapf_mj.prediction.config import PredictionConfig
from maapf_mj.prediction.metrics import Scores, ade, fde, mse, score
from maapf_mj.prediction.online import Prediction, Predictor
from maapf_mj.prediction.registry import (MODELS, PREDICTORS, BatchPrediction, build_model,
                                          make_predictor, predict_batch, predict_batch_full,
                                          predictor_from_config)
from maapf_mj.prediction.windows import WindowSet

__all__ = [
    "MODELS", "PREDICTORS", "BatchPrediction", "Prediction", "PredictionConfig", "Predictor",
    "Scores", "WindowSet", "ade", "build_model", "fde", "make_predictor", "mse",
    "predict_batch", "predict_batch_full", "predictor_from_config", "score",
]
