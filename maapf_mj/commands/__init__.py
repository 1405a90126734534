"""One module per ``maapf`` sub-command; see :mod:`maapf_mj.cli`."""

SUMMARIES: dict[str, str] = {
    "plan": "plan a scenario's global path and print its Table 2 metrics",
    "planners": "compare traditional, ablated and improved A* (paper Table 2)",
    "movingai": "check traditional A* against a MovingAI benchmark's optimal lengths",
    "run": "run one episode (point robot or MuJoCo robot) and print its summary",
    "scene": "export the MuJoCo scene of a scenario as MJCF",
    "bench": "benchmark methods over seeded scene suites (success, safety, BARN score)",
    "predictors": "compare the obstacle predictors (AR, KF, PF, CV)",
    "figures": "regenerate the figures the docs embed (the plots extra)",
    "recover": "repair the .rrd.partial recording a killed run left",
}
"""Sub-command → its one line in ``maapf --help``, which lists the commands from this table
alone (importing no command module, hence neither numpy nor numba nor MuJoCo)."""
