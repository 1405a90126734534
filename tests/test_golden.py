"""Behaviour is unchanged: episodes of the shipped scenarios give exactly the summaries recorded
before the one-loop refactor (``tests/data/golden_summaries.json``, ``maapf run SCEN --robot R
--method M --json --events --no-rrd`` minus the wall-clock fields), on both plants.

The subset covers every scenario in ``sim/``, both plants and every navigator strategy (fusion
with the improved, conventional-escape and traditional-planner variants, reactive, path
following); ``paper_table4`` with ``maapf`` on both plants is the paper's Table 4 run.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import SIM
from maapf_mj.loop import run_episode
from maapf_mj.scenario import load_scenario

GOLDEN = json.loads((Path(__file__).parent / "data" / "golden_summaries.json").read_text())


def _json(value) -> str:
    return json.dumps(value, sort_keys=True)


@pytest.mark.parametrize("key", sorted(GOLDEN))
def test_summary_is_exactly_the_recorded_one(key):
    scenario, plant, method = key.split("/")
    s = run_episode(load_scenario(SIM / f"{scenario}.toml"), plant=plant, method=method)
    got = json.loads(_json(s.as_dict(include_events=True)))
    got.pop("wall_time"), got.pop("real_time_factor")
    want = GOLDEN[key]
    assert sorted(got) == sorted(want)
    assert {k: got[k] for k in want if _json(got[k]) != _json(want[k])} == {}
