"""Time one control cycle of the sampling controllers (DWA, MPPI) on a busy scene.

    python benchmarks/bench_controllers.py [--repeat 200] [--samples 1000] [--steps 40]

The scene: a 20 m straight global path, 8 static cylinders within reach of the robot and 3
movers with 10-knot forecasts. It prints the median and 90th percentile of

- one ``mppi`` cycle with ``--samples`` sequences × ``--steps`` steps (goal: < 10 ms),
- one ``dwa`` cycle with the default 11 × 21 twists × 25 steps (goal: < 5 ms),
- the baselines measured in the same run: the MPPI costs of the same sequences in numpy
  (:func:`~maapf_mj.local.mppi.rollout_costs`, what the compiled kernel replaced) against the
  kernel alone, and one pure-pursuit tracker call (what MAAPF's plants run per tick),

as wall-clock and CPU (``process_time``) medians, with the machine's load average (the
machines are shared: quote ratios and medians; CPU time suffers less from a crowded machine).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from maapf_mj.control import TrackerParams, pursue
from maapf_mj.local.controller_cfg import DwaCfg, TwistLimits
from maapf_mj.local.dwa import DwaController
from maapf_mj.local.mppi import (
    _PATH_STRIDE, MppiCfg, MppiController, _costs_kernel, _weights, rollout_costs)
from maapf_mj.local.rollout import MoverForecast


def _times(fn, repeat: int) -> np.ndarray:
    """(repeat, 2) wall-clock and CPU seconds of ``fn(i)``."""
    out = np.empty((repeat, 2))
    for i in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        fn(i)
        out[i] = time.perf_counter() - wall, time.process_time() - cpu
    return out


def _scene():
    path = np.stack([np.linspace(0.0, 20.0, 41), np.zeros(41)], axis=1)
    rng = np.random.default_rng(0)
    statics = np.column_stack([rng.uniform(1.0, 4.0, 8), rng.choice([-1.0, 1.0], 8)
                               * rng.uniform(0.8, 2.0, 8), np.full(8, 0.3)])
    t = np.arange(11.0)
    starts = np.array([[3.0, 3.0], [4.0, -2.5], [6.0, 0.5]])
    vel = np.array([[0.0, -0.5], [-0.2, 0.4], [-0.5, 0.0]])
    forecast = MoverForecast(("a", "b", "c"), np.full(3, 0.35), np.tile(t, (3, 1)),
                             starts[:, None] + vel[:, None] * t[None, :, None])
    return path, statics, forecast


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=40)
    args = ap.parse_args()
    path, statics, forecast = _scene()
    limits = TwistLimits(v_min=0.0, v_max=0.5, w_max=2.0)
    pose = np.array([0.5, 0.1, 0.05])
    bounds = ((-1.0, -5.0), (21.0, 5.0))

    mcfg = MppiCfg(batch_size=args.samples, time_steps=args.steps)
    mppi = MppiController(mcfg, limits, path, statics, 0.22, bounds, seed=0)
    dwa = DwaController(DwaCfg(), limits, path, statics, 0.22, bounds)
    mppi.command(0.0, pose, forecast)
    dwa.command(0.0, pose, forecast)
    tracker = TrackerParams()
    scene = mppi.scene(0.0, pose, forecast)
    eps = np.random.default_rng(1).normal(0.0, 1.0, (args.samples, args.steps, 2)) * mppi.std
    controls = np.clip(mppi.nominal + eps, mppi.lo, mppi.hi)

    rows = {
        f"mppi cycle ({args.samples} × {args.steps})":
            _times(lambda i: mppi.command(mcfg.model_dt * (i + 1), pose, forecast), args.repeat),
        "mppi costs, compiled kernel": _times(lambda i: _costs_kernel(
            pose, mppi.nominal, eps, mppi.lo, mppi.hi, mcfg.model_dt, *scene.arrays(),
            _PATH_STRIDE, mcfg.inflation, _weights(mcfg)), args.repeat),
        "baseline: mppi costs in numpy (rollout_costs)":
            _times(lambda i: rollout_costs(pose, controls, mcfg.model_dt, scene, mcfg), args.repeat),
        f"dwa cycle ({DwaCfg().v_samples} × {DwaCfg().w_samples} × {DwaCfg().steps})":
            _times(lambda i: dwa.command(DwaCfg().dt * (i + 1), pose, forecast), args.repeat),
        "baseline: pure-pursuit call": _times(lambda i: pursue(path, pose[:2], pose[2], tracker),
                                              args.repeat),
    }
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} CPUs, "
          f"{args.repeat} repeats")
    print(f"{'':48s} {'wall median ms':>14s} {'wall p90 ms':>11s} {'CPU median ms':>13s}")
    for name, t in rows.items():
        print(f"{name:48s} {1e3 * np.median(t[:, 0]):14.3f} {1e3 * np.percentile(t[:, 0], 90):11.3f}"
              f" {1e3 * np.median(t[:, 1]):13.3f}")


if __name__ == "__main__":
    main()
