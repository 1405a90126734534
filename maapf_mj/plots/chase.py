"""The MuJoCo chase camera as a video (``maapf run --robot mujoco --video FILE
--video-view chase``): an episode observer that renders the model's ``chase`` camera off-screen
every ``speed / fps`` s of simulated time and appends the frame to the file as it goes (frames
are never all held in memory)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from maapf_mj.episode import EpisodeStart, EpisodeSummary, TickState
from maapf_mj.errors import SimulationError


class ChaseVideo:
    """Observer writing ``path`` (``.mp4`` or ``.gif``) at ``fps``, ``speed`` × real time."""

    def __init__(self, path: str | Path, *, fps: float = 15.0, speed: float = 2.0,
                 size: tuple[int, int] = (640, 480)) -> None:
        self.path = Path(path)
        self.fps, self.speed, self.size = fps, speed, size
        self.frames = 0
        self._next = 0.0
        self._renderer: Any = None
        self._writer: Any = None
        self._bar: Any = None

    def on_start(self, start: EpisodeStart) -> None:
        from maapf_mj.plots.video import open_writer
        from maapf_mj.progress import progress

        world = start.world
        if "model" not in world:
            raise SimulationError("the chase camera needs the MuJoCo robot (--robot mujoco)")
        width, height = self.size
        try:
            self._renderer = mujoco.Renderer(world["model"], height=height, width=width)
        except Exception as exc:  # mujoco raises RuntimeError/ValueError from the GL backend
            backend = os.environ.get("MUJOCO_GL", "unset")
            raise SimulationError(f"cannot render the chase camera with MUJOCO_GL={backend}: "
                                  f"{exc}") from None
        self._data, self._camera = world["data"], world.get("camera", -1)
        self._writer = open_writer(self.path, self.fps)
        total = math.ceil(start.scenario.sim.duration * self.fps / self.speed)
        self._bar = progress(total=total, desc=f"video {self.path.name}", unit="frame")

    def on_tick(self, state: TickState) -> None:
        if state.t + 1e-9 < self._next:
            return
        self._next += self.speed / self.fps
        self._renderer.update_scene(self._data, camera=self._camera)
        self._writer.append_data(np.asarray(self._renderer.render()))
        self.frames += 1
        self._bar.update()

    def on_end(self, summary: EpisodeSummary | None) -> None:
        for thing in (self._bar, self._writer, self._renderer):
            if thing is not None:
                thing.close()
