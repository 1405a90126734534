"""ETH/UCY pedestrian tracks (Pellegrini et al. 2009; Lerner et al. 2007) and the standard
evaluation protocol.

Files are the Social-GAN text format: whitespace-separated ``frame ped_id x y`` per line,
positions in metres, frame ids 10 apart (0.4 s, 2.5 Hz), ids written as floats. A pedestrian's
track is split wherever consecutive frames are not exactly 10 apart. Protocol: every window of
20 consecutive frames of one pedestrian (every start frame), 8 observed and 12 predicted.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from maapf_mj.errors import DataError
from maapf_mj.prediction.windows import WindowSet

FRAME_STEP = 10
"""Frame-id difference of consecutive samples."""
DT = 0.4
"""s between consecutive samples."""
N_OBSERVED = 8
N_PREDICTED = 12

DATASETS: dict[str, tuple[str, ...]] = {
    "eth": ("biwi_eth.txt",),
    "hotel": ("biwi_hotel.txt",),
    "univ": ("students001.txt", "students003.txt"),
    "zara1": ("crowds_zara01.txt",),
    "zara2": ("crowds_zara02.txt",),
}
"""Data set name → its files in the ``ethucy`` folder (univ pools both students files)."""


def read_tracks(path: str | Path) -> list[np.ndarray]:
    """The tracks ``(n_i, 2)`` (m, every 0.4 s, no gaps) in one file, by pedestrian then time."""
    return [xy for _, xy in read_timed_tracks(path)]


def read_timed_tracks(path: str | Path) -> list[tuple[np.ndarray, np.ndarray]]:
    """The tracks of :func:`read_tracks` with their times: ``(times (n_i,) s, xy (n_i, 2) m)``,
    time = frame id / 10 × 0.4 s."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise DataError(f"ETH/UCY file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"cannot read ETH/UCY file {path}: {exc}") from None
    rows = []
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = []
        if len(values) != 4 or not np.isfinite(values).all():
            raise DataError(f"{path}:{number}: expected 4 numbers 'frame ped_id x y', "
                            f"got {line.strip()[:60]!r}")
        rows.append(values)
    if not rows:
        raise DataError(f"{path}: no track data")
    data = np.array(rows)
    data = data[np.lexsort((data[:, 0], data[:, 1]))]
    new_track = (np.diff(data[:, 1]) != 0) | (np.diff(data[:, 0]) != FRAME_STEP)
    cuts = np.flatnonzero(new_track) + 1
    times = np.split(data[:, 0] / FRAME_STEP * DT, cuts)
    return list(zip(times, np.split(data[:, 2:4], cuts)))


def windows_of(tracks: list[np.ndarray], length: int = N_OBSERVED + N_PREDICTED) -> np.ndarray:
    """Every run of ``length`` consecutive samples of every track → ``(W, length, 2)``."""
    parts = [np.lib.stride_tricks.sliding_window_view(t, (length, 2))[:, 0]
             for t in tracks if len(t) >= length]
    return np.concatenate(parts) if parts else np.empty((0, length, 2))


def load_dataset(root: str | Path, name: str) -> WindowSet:
    """The standard-protocol windows of data set ``name`` from the ``ethucy`` folder ``root``."""
    if name not in DATASETS:
        raise DataError(f"unknown ETH/UCY data set {name!r} (choose from {', '.join(DATASETS)})")
    tracks = [t for f in DATASETS[name] for t in read_tracks(Path(root) / f)]
    return WindowSet.split(name, DT, windows_of(tracks), N_OBSERVED)
