"""Frames of the scene camera (MuJoCo runs only), rendered off-screen with ``mujoco.Renderer``
and logged as JPEG at ``camera/image`` at a low rate. Headless machines need ``MUJOCO_GL=egl``
(GPU) or ``MUJOCO_GL=osmesa`` (CPU) set before ``mujoco`` is imported."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import mujoco
import rerun as rr

from maapf_mj.errors import SimulationError
from maapf_mj.viz import entities as E


class CameraRecorder:
    """Renders ``world["data"]`` through the model's first camera (or the free camera)."""

    def __init__(self, world: Mapping[str, Any], *, rate: float, size: tuple[int, int]) -> None:
        model, self._data = world.get("model"), world.get("data")
        if model is None or self._data is None:
            raise SimulationError("camera frames need a MuJoCo run (the point plant has no model/data)")
        width, height = size
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # mujoco raises RuntimeError/ValueError from the GL backend
            backend = os.environ.get("MUJOCO_GL", "unset")
            raise SimulationError(f"cannot render camera frames with MUJOCO_GL={backend} (headless "
                                  f"machines need MUJOCO_GL=egl or osmesa): {exc}") from None
        self._camera = world.get("camera", 0 if model.ncam > 0 else -1)
        self._period = 1.0 / rate
        self._next = 0.0

    def maybe_log(self, rec: rr.RecordingStream, step: int, t: float) -> None:
        if t + 1e-9 < self._next:
            return
        self._next = (math.floor(t / self._period + 1e-9) + 1) * self._period  # on a fixed grid
        self._renderer.update_scene(self._data, camera=self._camera)
        rec.set_time(E.STEP, sequence=step)
        rec.set_time(E.SIM_TIME, duration=t)
        rec.log(E.CAMERA, rr.Image(self._renderer.render()).compress(jpeg_quality=80))

    def close(self) -> None:
        self._renderer.close()
