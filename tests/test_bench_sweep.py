"""Sweeps: worker-count independence, resume after interruption, crashes and rejections recorded."""

import json

import pytest

from maapf_mj.bench import sweep
from maapf_mj.bench.generate import InfeasibleScenarioError
from maapf_mj.bench.metrics import TIMING_FIELDS
from maapf_mj.bench.report import aggregate, markdown_table
from maapf_mj.bench.log import EpisodeLog
from maapf_mj.bench.spec import EpisodeSpec, plan_sweep
from maapf_mj.bench.sweep import run_sweep

SPECS = plan_sweep(["random"], difficulty="easy", n=1, seed=0, methods=["maapf", "astar"],
                   predictors=["cv"]) + [
    EpisodeSpec(suite="random", difficulty="easy", seed=0, method="nope", predictor="ar")]


def _comparable(records):
    return sorted(({k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records),
                  key=lambda r: r["key"])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same sweep on one worker (in this process) and on a pool of 2 worker processes."""
    out = {}
    for executor, workers in (("serial", 1), ("process", 2)):
        res = run_sweep(SPECS, tmp_path_factory.mktemp(executor), executor=executor, workers=workers)
        assert res.ran == len(SPECS) and res.skipped == 0
        out[workers] = EpisodeLog(res.log).records()
    return out


def test_plan_sweep_configurations():
    specs = plan_sweep(["random", "barn"], difficulty="medium", n=3, seed=10,
                       methods=["maapf", "astar", "astar+apf"], predictors=["kf", "ar"])
    configs = {(s.method, s.predictor) for s in specs}
    assert configs == {("maapf", "kf"), ("maapf", "ar"), ("astar", "-"), ("astar+apf", "kf")}
    assert len(specs) == 2 * 3 * 4 and {s.seed for s in specs} == {10, 11, 12}
    assert len({s.key for s in specs}) == len(specs)


def test_results_do_not_depend_on_worker_count(runs):
    one, two = _comparable(runs[1]), _comparable(runs[2])
    assert one == two
    ran = [r for r in one if r["outcome"] not in ("error", "rejected")]
    assert len(ran) == 2 and all(r["ticks"] > 0 and r["path_length"] > 0 for r in ran)
    for r in ran:  # a failure says why, from the runner's events
        assert (r["failure"] is None) == r["success"]
        if r["outcome"] == "collided":
            assert "collision with" in r["failure"]


def test_a_crash_in_a_worker_is_an_error_record(runs):
    [bad] = [r for r in runs[2] if r["method"] == "nope"]
    assert bad["outcome"] == "error"
    assert bad["error"].startswith("MethodError: unknown method 'nope' (choose from maapf, ")
    assert sum(r["outcome"] != "error" for r in runs[2]) == len(SPECS) - 1  # the sweep went on


def test_interrupted_sweep_resumes_where_it_stopped(runs, tmp_path):
    def interrupt_after_one(done, total, record):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(SPECS, tmp_path, executor="serial", progress=interrupt_after_one)
    log = tmp_path / "episodes.jsonl"
    assert len(log.read_text().splitlines()) == 1
    with log.open("a") as fh:  # killed in the middle of writing the second record
        fh.write('{"key": "random/easy/0/astar/-/po')
    res = run_sweep(SPECS, tmp_path, executor="serial")
    assert (res.ran, res.skipped) == (len(SPECS) - 1, 1)
    lines = log.read_text().splitlines()
    assert len(lines) == len(SPECS) and all(json.loads(line) for line in lines)
    assert _comparable(EpisodeLog(log).records()) == _comparable(runs[1])
    assert run_sweep(SPECS, tmp_path, executor="serial").ran == 0


def test_runner_crash_and_rejection_are_recorded(monkeypatch, tmp_path):
    real = sweep.loop.run_episode

    def flaky(scenario, *, method, **kw):
        if method == "astar":
            raise RuntimeError("boom")
        return real(scenario, method=method, **kw)

    def make(suite, difficulty, seed, data):
        if seed == 1:
            raise InfeasibleScenarioError("random-easy-1: no feasible scenario in 25 attempts; last reason: x")
        return real_make(suite, difficulty, seed, data)

    real_make = sweep.make_scenario
    monkeypatch.setattr(sweep.loop, "run_episode", flaky)
    monkeypatch.setattr(sweep, "make_scenario", make)
    specs = plan_sweep(["random"], difficulty="easy", n=2, seed=0, methods=["maapf", "astar"],
                       predictors=["cv"])
    res = run_sweep(specs, tmp_path, executor="serial")
    recs = {r["key"]: r for r in EpisodeLog(res.log).records()}
    crashed = recs["random/easy/0/astar/-/point"]
    assert crashed["outcome"] == "error" and crashed["error"] == "RuntimeError: boom"
    assert crashed["where"].startswith("test_bench_sweep.py:")
    assert recs["random/easy/0/maapf/cv/point"]["outcome"] not in ("error", "rejected")
    for key in ("random/easy/1/maapf/cv/point", "random/easy/1/astar/-/point"):
        assert recs[key]["outcome"] == "rejected" and recs[key]["reason"].startswith("random-easy-1:")
    rows = {r.method: r for r in aggregate(recs.values())}
    assert rows["astar"].n == 1 and rows["astar"].rejected == 1  # rejected: not in the rates
    assert rows["astar"].rates["error"].value == 1.0 and rows["astar"].rates["success"].value == 0.0
    assert "1 errors" in markdown_table(list(rows.values()))


def test_ray_executor_matches_the_pool(runs, tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        res = run_sweep(SPECS, tmp_path, executor="ray", workers=2)
    finally:
        ray.shutdown()
    assert _comparable(EpisodeLog(res.log).records()) == _comparable(runs[2])


def test_mujoco_episode_records_repeat_for_the_same_seed():
    spec = EpisodeSpec(suite="random", difficulty="easy", seed=0, method="maapf", predictor="cv",
                       robot="mujoco")
    first, second = sweep.run_episode(spec), sweep.run_episode(spec)
    assert first["outcome"] not in ("error", "rejected"), first.get("error")
    assert _comparable([first]) == _comparable([second])
