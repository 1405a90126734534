"""The online predictor: observations with timestamps in, predictions out; shared math with the
batch path; resampling of irregular observations; error messages."""

from __future__ import annotations

import numpy as np
import pytest

from maapf_mj.errors import PredictionError
from maapf_mj.prediction import (PREDICTORS, PredictionConfig, make_predictor, predict_batch,
                                 predict_batch_full, predictor_from_config)
from maapf_mj.prediction.online import Observations, resample


def _track(n, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n)[:, None]
    return np.array([2.0, 1.0]) + np.array([0.6, -0.4]) * t + 0.02 * t**2 \
        + rng.normal(0, 0.1, (n, 2))


@pytest.mark.parametrize("name", PREDICTORS)
def test_online_equals_batch_on_regular_samples(name):
    hist = _track(16)
    pred = make_predictor(name, dt=0.5, seed=3)
    for i, xy in enumerate(hist):
        pred.observe(10.0 + 0.5 * i, xy)
    out = pred.predict(9)
    ref = predict_batch_full(name, hist[None], 9, 0.5, seed=3)
    np.testing.assert_allclose(out.positions, ref.positions[0], atol=1e-12)
    if ref.cov is None:
        assert out.cov is None
    else:
        np.testing.assert_allclose(out.cov, ref.cov[0], atol=1e-12)
    np.testing.assert_allclose(out.times, 10.0 + 0.5 * np.arange(16, 25))
    assert pred.n_observations == 16


def test_online_keeps_only_the_latest_history_points():
    hist = _track(30)
    pred = make_predictor("ar", dt=1.0, history=16)
    for i, xy in enumerate(hist):
        pred.observe(float(i), xy)
    np.testing.assert_allclose(pred.resampled_history(), hist[-16:])
    np.testing.assert_allclose(pred.predict(5).positions,
                               predict_batch("ar", hist[None, -16:], 5, 1.0)[0])
    assert pred.n_observations == 30


@pytest.mark.parametrize("name", ["ar", "kf", "cv"])
def test_irregular_gappy_observations_of_a_line_predict_the_line(name):
    rng = np.random.default_rng(1)
    times = np.sort(rng.uniform(0.0, 12.0, 40))
    times = times[(times < 4.0) | (times > 7.5)]  # a 3.5 s gap
    start, vel = np.array([1.0, 5.0]), np.array([0.8, -0.3])
    pred = make_predictor(name, dt=1.0)
    for t in times:
        pred.observe(t, start + vel * t)
    out = pred.predict(6)
    np.testing.assert_allclose(out.positions, start + vel * out.times[:, None], atol=1e-9)
    np.testing.assert_allclose(out.times, times[-1] + np.arange(1, 7))


def test_resample_interpolates_linearly_onto_the_grid_ending_at_the_last_observation():
    times = np.array([0.0, 0.3, 1.7, 2.0, 3.1])
    xy = np.column_stack([times**2, -times])
    grid = resample(times, xy, 1.0, 16)
    tk = np.array([0.1, 1.1, 2.1, 3.1])
    x_ref = np.interp(tk, times, times**2)
    np.testing.assert_allclose(grid, np.column_stack([x_ref, -tk]))


def test_observations_spanning_less_than_dt_give_a_constant_velocity_prediction():
    pred = make_predictor("kf", dt=1.0)
    pred.observe(5.0, (0.0, 0.0))
    pred.observe(5.1, (0.05, 0.1))
    pred.observe(5.2, (0.1, 0.2))
    np.testing.assert_allclose(pred.resampled_history(), [[-0.4, -0.8], [0.1, 0.2]])
    np.testing.assert_allclose(pred.predict(3).positions, [[0.6, 1.2], [1.1, 2.2], [1.6, 3.2]],
                               atol=1e-12)


def test_same_time_observation_replaces_the_previous_one_and_reset_forgets():
    pred = make_predictor("cv", dt=1.0)
    pred.observe(0.0, (0.0, 0.0))
    pred.observe(1.0, (9.0, 9.0))
    pred.observe(1.0, (1.0, 0.0))
    np.testing.assert_allclose(pred.predict(2).positions, [[2.0, 0.0], [3.0, 0.0]])
    pred.reset()
    assert pred.n_observations == 0
    with pytest.raises(PredictionError, match="cannot predict from no observations"):
        pred.predict(2)


def test_predictors_sharing_observations_predict_what_each_alone_does():
    # The tracker's four predictors of a mover share one Observations: each observation is
    # recorded once, the history resampled once per observation (the same read-only array for
    # every model), and every prediction is bit for bit the one of a predictor of its own.
    rng = np.random.default_rng(3)
    shared = Observations(dt=0.4, history=8)
    together = [make_predictor(n, dt=0.4, seed=i, history=8, observations=shared)
                for i, n in enumerate(PREDICTORS)]
    alone = [make_predictor(n, dt=0.4, seed=i, history=8) for i, n in enumerate(PREDICTORS)]
    t = 0.0
    for k, xy in enumerate(_track(40, seed=5)):
        t += float(rng.uniform(0.05, 0.3))
        shared.observe(t, xy)
        for p in alone:
            p.observe(t, xy)
        if k < 2:
            continue
        hist = together[0].resampled_history()
        assert all(p.resampled_history() is hist for p in together) and not hist.flags.writeable
        for a, b in zip(together, alone):
            pa, pb = a.predict(6), b.predict(6)
            assert pa.times.tobytes() == pb.times.tobytes()
            assert pa.positions.tobytes() == pb.positions.tobytes()
            assert (pa.cov is None) == (pb.cov is None) and (pa.cov is None
                                                             or pa.cov.tobytes() == pb.cov.tobytes())
    assert all(p.n_observations == 40 for p in together)
    with pytest.raises(PredictionError) as info:
        make_predictor("cv", dt=0.5, history=8, observations=shared)
    assert str(info.value) == ("shared observations are on a grid of 8 points 0.4 s apart, not 8 "
                               "points 0.5 s apart")


def test_predictor_from_config_uses_the_scenario_parameters():
    cfg = PredictionConfig(predictor="pf", dt=0.5, history=8, particles=64, process_noise=0.1)
    pred = predictor_from_config(cfg, seed=4)
    assert pred.name == "pf" and pred.model.particles == 64 and pred.history == 8
    assert predictor_from_config(cfg, "ar").model.order == cfg.ar_order
    for name in PREDICTORS:  # every predictor accepts its config parameters
        predictor_from_config(cfg, name)


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(("histories", "horizon", "message"), [
    (np.zeros((1, 0, 2)), 3, "empty history: a prediction needs at least 2 observed positions"),
    (np.zeros((1, 1, 2)), 3, "one-point history: a prediction needs at least 2 observed positions"),
    (np.zeros((1, 5, 2)), 0, "horizon must be a positive number of steps, got 0"),
    (np.zeros((1, 5, 2)), -2, "horizon must be a positive number of steps, got -2"),
    (np.zeros((1, 5, 2)), 2.5, "horizon must be a positive number of steps, got 2.5"),
    (np.zeros((5, 2)), 3, "histories must have shape (W, T, 2), got (5, 2)"),
    (np.array([[[0.0, 0.0], [np.nan, 1.0]]] * 2), 3,
     "history 0 contains NaN or infinite positions"),
])
@pytest.mark.parametrize("name", PREDICTORS)
def test_batch_errors_are_exact(name, histories, horizon, message):
    with pytest.raises(PredictionError) as info:
        predict_batch(name, histories, horizon, 0.4)
    assert str(info.value) == message


def test_registry_errors_are_exact():
    with pytest.raises(PredictionError) as info:
        make_predictor("lstm", dt=1.0)
    assert str(info.value) == "unknown predictor 'lstm' (choose from ar, kf, pf, cv)"
    with pytest.raises(PredictionError) as info:
        make_predictor("kf", dt=1.0, order=3)
    assert str(info.value) == ("unknown parameter 'order' for predictor 'kf' "
                               "(accepted: process_noise, measurement_noise)")
    with pytest.raises(PredictionError) as info:
        make_predictor("cv", dt=0.0)
    assert str(info.value) == "dt must be a positive period in seconds, got 0.0"
    with pytest.raises(PredictionError) as info:
        make_predictor("ar", dt=1.0, order=0)
    assert str(info.value) == "AR order must be an integer ≥ 1, got 0"


def test_online_errors_are_exact():
    pred = make_predictor("ar", dt=1.0)
    with pytest.raises(PredictionError) as info:
        pred.observe(0.0, (np.nan, 1.0))
    assert str(info.value) == "observation at t=0.0 s is not finite: [nan, 1.0]"
    pred.observe(2.0, (0.0, 0.0))
    with pytest.raises(PredictionError) as info:
        pred.predict(3)
    assert str(info.value) == ("cannot predict from one observation: a prediction needs at "
                               "least 2 observed positions")
    with pytest.raises(PredictionError) as info:
        pred.observe(1.0, (0.0, 0.0))
    assert str(info.value) == ("observation at t=1.0 s is earlier than the previous one "
                               "at t=2.0 s")
    pred.observe(3.0, (1.0, 0.0))
    with pytest.raises(PredictionError) as info:
        pred.predict(0)
    assert str(info.value) == "horizon must be a positive number of steps, got 0"
    assert pred.n_observations == 2


def test_prediction_section_of_a_scenario_parses_into_model_parameters():
    from maapf_mj.schema import from_table

    cfg = from_table(PredictionConfig, {"predictor": "kf", "process_noise": 0.1,
                                        "ar_max_root": 1e9, "particles": 50},
                     "[prediction]")
    assert cfg.model_params("kf") == {"process_noise": 0.1, "measurement_noise": 0.1}
    assert cfg.model_params("ar")["max_root"] == 1e9
    assert predictor_from_config(cfg).model.process_noise == 0.1
