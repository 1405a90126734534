"""rerun logging at the edge of the package; nothing outside it imports ``rerun``.

One concept per module: :mod:`~maapf_mj.viz.entities` (entity paths), :mod:`~maapf_mj.viz.logger`
(the episode observer), :mod:`~maapf_mj.viz.scene` (static scene), :mod:`~maapf_mj.viz.robot`
(robot geoms), :mod:`~maapf_mj.viz.blueprint` (viewer layouts), :mod:`~maapf_mj.viz.predictors`
(the predictor comparison), :mod:`~maapf_mj.viz.options` / :mod:`~maapf_mj.viz.stream` /
:mod:`~maapf_mj.viz.session` (command-line options, the stream, a run's recording),
:mod:`~maapf_mj.viz.readback` (reading a file back). Import the submodule you need: the package
itself imports nothing, so ``maapf --help`` does not pay for importing rerun.
"""
