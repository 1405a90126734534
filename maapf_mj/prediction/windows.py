"""A set of evaluation windows: observed histories and their true futures, one sampling period."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WindowSet:
    """``observed`` ``(W, T, 2)`` and ``future`` ``(W, H, 2)`` positions (m), ``dt`` s apart.

    ``future`` is the ground truth the predictions are scored against; ``observed`` may carry
    measurement noise. ``name`` labels the data set in tables (``eth``, ``paper-arc``, …).
    """

    name: str
    dt: float
    observed: np.ndarray
    future: np.ndarray

    def __post_init__(self) -> None:
        if self.observed.ndim != 3 or self.future.ndim != 3 \
                or self.observed.shape[0] != self.future.shape[0]:
            raise ValueError(f"observed (W, T, 2) and future (W, H, 2) disagree: "
                             f"{self.observed.shape} vs {self.future.shape}")

    @property
    def n_windows(self) -> int:
        return self.observed.shape[0]

    @property
    def horizon(self) -> int:
        return self.future.shape[1]

    @classmethod
    def split(cls, name: str, dt: float, tracks: np.ndarray, n_observed: int) -> WindowSet:
        """Split full tracks ``(W, T+H, 2)`` into the first ``n_observed`` and the rest."""
        return cls(name, dt, tracks[:, :n_observed], tracks[:, n_observed:])

    @classmethod
    def concatenate(cls, name: str, parts: list[WindowSet]) -> WindowSet:
        """Pool window sets of equal ``dt`` and shapes under a new name."""
        return cls(name, parts[0].dt, np.concatenate([p.observed for p in parts]),
                   np.concatenate([p.future for p in parts]))
