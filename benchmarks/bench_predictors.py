"""Time the four predictors on every ETH/UCY window (about 34 k, 8 observed, 12 predicted).

    python benchmarks/bench_predictors.py [--data DIR] [--repeat 3] [--sample 300]

For each predictor it prints the batch time over all windows (best of ``--repeat``), the time
per window, and a per-window baseline measured in the same run on ``--sample`` windows:
``Predictor.predict`` called once per window (what the simulator does), and for the Kalman
filter also a plain filterpy ``KalmanFilter`` loop per window, so the ratios say what the
vectorisation buys on this machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from maapf_mj.data import data_dir
from maapf_mj.prediction import PREDICTORS, make_predictor, predict_batch
from maapf_mj.prediction.ethucy import DATASETS, load_dataset
from maapf_mj.prediction.kalman import initial_covariance, initial_state, make_filter
from maapf_mj.prediction.windows import WindowSet


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def _online(name: str, hist: np.ndarray, dt: float, horizon: int) -> None:
    pred = make_predictor(name, dt=dt, history=hist.shape[1])
    for track in hist:
        pred.reset()
        for i, xy in enumerate(track):
            pred.observe(i * dt, xy)
        pred.predict(horizon)


def _filterpy_loop(hist: np.ndarray, dt: float, horizon: int) -> None:
    for track in hist:
        kf = make_filter(dt, 0.25, 0.1)
        kf.x = initial_state(track[0][None], track[1][None], dt)[0]
        kf.P = initial_covariance(dt, 0.1)
        for z in track[2:]:
            kf.predict()
            kf.update(z)
        for _ in range(horizon):
            kf.predict()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None, help="data directory holding ethucy/")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sample", type=int, default=300)
    args = parser.parse_args()
    root = data_dir(args.data, "ethucy")
    ws = WindowSet.concatenate("ethucy", [load_dataset(root, n) for n in DATASETS])
    hist, dt, horizon = ws.observed, ws.dt, ws.horizon
    sample = hist[:: max(1, ws.n_windows // args.sample)][: args.sample]
    print(f"{ws.n_windows} ETH/UCY windows ({hist.shape[1]} observed, {horizon} predicted); "
          f"per-window baselines on {len(sample)} windows")
    print(f"{'predictor':<9} {'batch s':>8} {'µs/window':>10} {'online µs':>10} "
          f"{'online/batch':>12}")
    total = 0.0
    for name in PREDICTORS:
        batch = _best(lambda: predict_batch(name, hist, horizon, dt), args.repeat)
        total += batch
        per_batch = batch / ws.n_windows
        per_online = _best(lambda: _online(name, sample, dt, horizon), 1) / len(sample)
        print(f"{name:<9} {batch:>8.3f} {per_batch * 1e6:>10.2f} {per_online * 1e6:>10.1f} "
              f"{per_online / per_batch:>11.0f}x")
    print(f"all four predictors, all windows: {total:.2f} s")
    loop = _best(lambda: _filterpy_loop(sample, dt, horizon), 1) / len(sample)
    kf = _best(lambda: predict_batch("kf", hist, horizon, dt), args.repeat) / ws.n_windows
    print(f"filterpy KalmanFilter loop: {loop * 1e6:.1f} µs/window; batch kf is "
          f"{loop / kf:.0f}x faster")


if __name__ == "__main__":
    main()
