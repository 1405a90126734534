# %% [markdown]
# # maapf_mj from Python: an episode as arrays
#
# Each `# %%` cell runs in order, in a notebook (VS Code, Jupyter with jupytext) or as a script
# (`python3 docs/notebook_example.py`); `tests/test_notebook.py` runs every cell.

# %% Run the paper's Table 4 scenario on the point robot
from pathlib import Path

import numpy as np

import maapf_mj

REPO = Path(__file__).resolve().parents[1] if "__file__" in globals() else Path.cwd()
ep = maapf_mj.run_episode(REPO / "sim" / "paper_table4.toml", robot="point", method="maapf",
                          seed=0)
print(ep.summary.outcome, f"{ep.summary.time:.1f} s", f"{ep.path_length:.2f} m")

# %% The trajectory and the navigator's mode, one row per control tick
local = ep.mode == "local"
print(f"{len(ep.t)} ticks, {local.mean():.0%} of them on a local path, "
      f"top speed {ep.speed.max():.2f} m/s, closest approach {ep.clearance.min():.2f} m")
assert np.allclose(ep.robot_xy[-1], ep.summary.final_xy)

# %% What the sensor saw, and how well each predictor did on it
for name, f in ep.forecasts.items():
    print(f"{name}: {len(f.t)} forecasts, ADE {f.ade.mean():.2f} m, FDE {f.fde.mean():.2f} m")
print(f"{len(ep.detection_t)} detections of {sorted(set(ep.detection_mover.tolist()))}")

# %% The local plans: where the robot was, where the local goal was, how long the path
for plan in ep.local_plans[:5]:
    print(f"t = {plan.t:5.1f} s at ({plan.robot_xy[0]:.1f}, {plan.robot_xy[1]:.1f}): "
          f"{len(plan.obstacles)} cylinders, path of {len(plan.path)} points")

# %% A benchmark scene, on both robots, compared
scene = maapf_mj.make_scenario("random", "easy", 7)
for robot in ("point", "mujoco"):
    s = maapf_mj.run_episode(scene, robot=robot, method="maapf", seed=7).summary
    print(f"{robot:>6}: {s.outcome}, {s.time:.1f} s, {s.collisions} collisions")

# %% Record to rerun and read the recording back as pyarrow tables
import tempfile

rrd = Path(tempfile.mkdtemp()) / "table4.rrd"
maapf_mj.run_episode(REPO / "sim" / "paper_table4.toml", robot="point", seed=0, record=rrd)
static, temporal = maapf_mj.read_tables(rrd)
robot = temporal["world/robot"]
print(robot.num_rows, "rows of", robot.column_names)
# In a notebook with the notebook extra: import rerun as rr; rr.notebook_show(...) — see
# docs/notebook.md.

# %% Draw it (the plots extra)
from maapf_mj.plots.episode import episode_figure

fig = episode_figure(ep)
fig.savefig(Path(tempfile.mkdtemp()) / "table4.png", dpi=80)
