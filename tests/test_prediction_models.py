"""The four predictor models against reference libraries (statsmodels, filterpy) and invariants."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.monte_carlo import systematic_resample as filterpy_systematic_resample
from statsmodels.tsa.ar_model import AutoReg, ar_select_order

from maapf_mj.prediction import predict_batch, predict_batch_full
from maapf_mj.prediction.ar import fit_ar, select_order, spectral_radius
from maapf_mj.prediction.kalman import initial_covariance, initial_state, make_filter
from maapf_mj.prediction.particle import systematic_resample


def _random_walks(n, length, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=(n, length)), axis=1) + rng.normal(0, 5, (n, 1))


def _noisy_tracks(n, length, seed=0, noise=0.1):
    rng = np.random.default_rng(seed)
    t = np.arange(length)[None, :, None]
    start = rng.uniform(0, 10, (n, 1, 2))
    vel = rng.uniform(-1, 1, (n, 1, 2))
    return start + vel * t + 0.05 * rng.normal(size=(n, 1, 2)) * t**2 \
        + rng.normal(0, noise, (n, length, 2))


def _linear_track(length, start=(3.0, -2.0), velocity=(0.7, 0.3)):
    t = np.arange(length, dtype=float)[:, None]
    return np.asarray(start) + np.asarray(velocity) * t


# --------------------------------------------------------------------------- AR


@pytest.mark.parametrize("order", [1, 2, 3, 5])
@pytest.mark.parametrize("length", [16, 40])
def test_ar_coefficients_equal_statsmodels(order, length):
    series = _random_walks(6, length, seed=order)
    coef = fit_ar(series, order)
    for row, c in zip(series, coef):
        ref = AutoReg(row, lags=order, trend="c").fit().params
        np.testing.assert_allclose(c, ref, rtol=0, atol=1e-8)


def test_ar_prediction_equals_statsmodels_dynamic_forecast():
    hist = _noisy_tracks(5, 16)
    pred = predict_batch("ar", hist, 9, 1.0, max_root=np.inf)
    for w in range(5):
        for d in range(2):
            res = AutoReg(hist[w, :, d], lags=2, trend="c").fit()
            ref = res.predict(start=16, end=24, dynamic=True)
            np.testing.assert_allclose(pred[w, :, d], ref, rtol=0, atol=1e-8)


def test_ar_order_selection_equals_statsmodels_aic_over_orders_from_one():
    series = _random_walks(8, 30, seed=3)
    series[:4] += np.sin(np.arange(30) * 0.9) * 4  # some series with a richer structure
    chosen = select_order(series, 4)
    for row, p in zip(series, chosen):
        ics = ar_select_order(row, 4, trend="c", ic="aic").aic
        best = min((v, len(k)) for k, v in ics.items() if k != 0)[1]
        assert p == best


def test_ar_with_aic_order_is_an_ar_of_the_chosen_order_per_series():
    hist = _noisy_tracks(4, 20, seed=5)
    pred = predict_batch("ar", hist, 6, 1.0, max_order=4, max_root=np.inf)
    for w in range(4):
        for d in range(2):
            p = int(select_order(hist[w, :, d][None], 4)[0])
            ref = AutoReg(hist[w, :, d], lags=p, trend="c").fit().predict(
                start=20, end=25, dynamic=True)
            np.testing.assert_allclose(pred[w, :, d], ref, atol=1e-8)


def test_ar_explosive_fit_falls_back_to_constant_velocity():
    t = np.arange(12.0)
    hist = np.stack([1.3**t, 0.5 * t], axis=-1)[None]
    assert spectral_radius(fit_ar(hist[0, :, 0][None], 2))[0] > 1.05
    guarded = predict_batch("ar", hist, 5, 1.0)
    cv = predict_batch("cv", hist, 5, 1.0)
    np.testing.assert_allclose(guarded[0, :, 0], cv[0, :, 0])
    free = predict_batch("ar", hist, 5, 1.0, max_root=np.inf)
    np.testing.assert_allclose(free[0, :, 0], 1.3 ** np.arange(12.0, 17.0), rtol=1e-6)


@pytest.mark.parametrize("length", [2, 3, 5])
def test_ar_short_history_is_constant_velocity(length):
    hist = _noisy_tracks(3, length)
    np.testing.assert_array_equal(predict_batch("ar", hist, 4, 1.0),
                                  predict_batch("cv", hist, 4, 1.0))


# --------------------------------------------------------------------------- exact on lines


@pytest.mark.parametrize("name", ["ar", "kf", "cv"])
@pytest.mark.parametrize("velocity", [(0.7, 0.3), (1.0, 0.0), (0.0, -2.5), (0.0, 0.0)])
def test_noise_free_linear_track_is_predicted_exactly(name, velocity):
    track = _linear_track(25, velocity=velocity)
    pred = predict_batch(name, track[None, :16], 9, 1.0)
    np.testing.assert_allclose(pred[0], track[16:], rtol=0, atol=1e-9)


def test_ar_extrapolates_a_constant_acceleration_exactly():
    t = np.arange(25.0)[:, None]
    track = 1.0 + 0.4 * t + 0.03 * t**2 * np.array([1.0, -0.5])
    pred = predict_batch("ar", track[None, :16], 9, 1.0)
    np.testing.assert_allclose(pred[0], track[16:], atol=1e-8)


# --------------------------------------------------------------------------- Kalman


def test_kalman_equals_filterpy_filter_per_window():
    hist = _noisy_tracks(7, 10, seed=2, noise=0.2)
    dt, q, r = 0.4, 0.3, 0.15
    out = predict_batch_full("kf", hist, 6, dt, process_noise=q, measurement_noise=r)
    for w in range(7):
        kf = make_filter(dt, q, r)
        kf.x = initial_state(hist[w, 0][None], hist[w, 1][None], dt)[0]
        kf.P = initial_covariance(dt, r)
        for z in hist[w, 2:]:
            kf.predict()
            kf.update(z)
        for h in range(6):
            kf.predict()
            np.testing.assert_allclose(out.positions[w, h], kf.x[[0, 2]], atol=1e-10)
            np.testing.assert_allclose(out.cov[w, h], kf.P[np.ix_([0, 2], [0, 2])], atol=1e-10)


def test_kalman_covariance_is_symmetric_psd_and_grows():
    cov = predict_batch_full("kf", _noisy_tracks(3, 16), 12, 0.4).cov
    np.testing.assert_allclose(cov, np.swapaxes(cov, -1, -2), atol=1e-12)
    assert np.linalg.eigvalsh(cov).min() >= -1e-12
    assert np.all(np.diff(np.trace(cov[0], axis1=-2, axis2=-1)) > 0)


def test_kalman_two_points_is_constant_velocity():
    hist = _noisy_tracks(4, 2)
    np.testing.assert_allclose(predict_batch("kf", hist, 5, 0.4),
                               predict_batch("cv", hist, 5, 0.4), atol=1e-12)


# --------------------------------------------------------------------------- particle filter


def test_systematic_resample_equals_filterpy_index_for_index():
    rng = np.random.default_rng(7)
    for trial in range(300):
        n = int(rng.integers(1, 80))
        w = rng.random(n) ** rng.uniform(0.2, 6.0)
        if trial % 3 == 0:
            w[rng.random(n) < 0.6] = 0.0
            w[-1] += 1e-3
        w /= w.sum()
        np.random.seed(trial)
        offset = np.random.random()
        np.random.seed(trial)
        try:
            ref = filterpy_systematic_resample(w)
        except IndexError:  # filterpy runs off the end when the weights sum to just under 1
            continue
        np.testing.assert_array_equal(systematic_resample(w[None], np.array([offset]))[0], ref)


def systematic_resample_closed_form(weights, offsets):
    """The vectorised closed form the kernel replaced (the oracle): the number of positions
    below each cumulative weight ``⌈N c_j − u⌉``, corrected by one where rounding disagrees with
    filterpy's comparison, each index repeated that many times."""
    n_windows, n = weights.shape
    u = offsets[:, None]
    cumulative = np.cumsum(weights, axis=1)
    below = np.clip(np.ceil(cumulative * n - u), 0, n)
    below += ((u + below) / n < cumulative) & (below < n)
    below -= ((u + below - 1) / n >= cumulative) & (below > 0)
    below[:, -1] = n
    counts = np.diff(below, prepend=0.0, axis=1).astype(np.intp)
    return np.repeat(np.tile(np.arange(n), n_windows), counts.ravel()).reshape(n_windows, n)


def test_systematic_resample_is_the_closed_form_index_for_index():
    rng = np.random.default_rng(17)
    for trial in range(400):
        n, windows = int(rng.integers(1, 250)), int(rng.integers(1, 4))
        w = rng.random((windows, n)) ** rng.uniform(0.2, 8.0)
        if trial % 3 == 0:
            w[rng.random((windows, n)) < 0.7] = 0.0
            w[:, -1] += 1e-3
        w /= w.sum(axis=1, keepdims=True)
        if trial % 4 == 1:  # sums a few ulps off 1 either way
            w *= 1.0 + rng.choice([-4e-16, 4e-16])
        u = rng.random(windows)
        if trial % 5 == 2:
            u[:] = 0.0
        np.testing.assert_array_equal(systematic_resample(w, u), systematic_resample_closed_form(w, u))


def test_systematic_resample_vectorised_rows_are_independent():
    rng = np.random.default_rng(1)
    w = rng.random((5, 30))
    w /= w.sum(axis=1, keepdims=True)
    u = rng.random(5)
    rows = np.stack([systematic_resample(w[i:i + 1], u[i:i + 1])[0] for i in range(5)])
    np.testing.assert_array_equal(systematic_resample(w, u), rows)


def test_particle_filter_is_seeded_and_leaves_global_random_state_alone():
    hist = _noisy_tracks(20, 8, seed=4)
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    a = predict_batch("pf", hist, 6, 0.4, seed=11)
    assert np.array_equal(np.random.get_state()[1], before)
    np.testing.assert_array_equal(a, predict_batch("pf", hist, 6, 0.4, seed=11))
    assert not np.allclose(a, predict_batch("pf", hist, 6, 0.4, seed=12))


def test_particle_filter_converges_to_the_kalman_filter_of_the_same_model():
    # Linear-Gaussian model: the exact posterior is the Kalman filter's; the PF's Monte-Carlo
    # error must shrink as the particles grow.
    track = _linear_track(16)
    hist = track[None] + np.random.default_rng(0).normal(0, 0.05, (30, 16, 2))
    model = dict(process_noise=0.01, measurement_noise=0.05)
    kf = predict_batch_full("kf", hist, 9, 1.0, **model)

    def rms(particles):
        pf = predict_batch_full("pf", hist, 9, 1.0, particles=particles, **model)
        np.testing.assert_allclose(pf.cov, np.swapaxes(pf.cov, -1, -2), atol=1e-12)
        assert np.linalg.eigvalsh(pf.cov).min() >= 0
        return np.sqrt(np.mean((pf.positions - kf.positions) ** 2))

    coarse, fine = rms(100), rms(3000)
    assert fine < 0.1 and fine < 0.5 * coarse


# --------------------------------------------------------------------------- all predictors


@pytest.mark.parametrize("name", ["ar", "kf", "pf", "cv"])
def test_predictions_are_finite_on_hard_histories(name):
    rng = np.random.default_rng(9)
    hist = np.concatenate([
        rng.normal(0, 3, (10, 8, 2)),                     # pure noise
        np.repeat(rng.normal(0, 3, (10, 1, 2)), 8, 1),    # standing still
        np.cumsum(rng.normal(0, 2, (10, 8, 2)), axis=1),  # erratic walks
    ])
    pred = predict_batch(name, hist, 12, 0.4)
    assert pred.shape == (30, 12, 2) and np.isfinite(pred).all()


@pytest.mark.parametrize("name", ["ar", "kf", "cv"])
def test_deterministic_predictors_treat_each_window_on_its_own(name):
    hist = _noisy_tracks(9, 16, seed=8)
    batch = predict_batch(name, hist, 9, 1.0)
    for w in range(9):
        np.testing.assert_allclose(batch[w], predict_batch(name, hist[w:w + 1], 9, 1.0)[0],
                                   atol=1e-12)


def test_aic_candidate_orders_are_capped_by_a_short_history():
    hist = _noisy_tracks(5, 8, seed=6)  # 8 points: at most AR(3)
    capped = predict_batch("ar", hist, 4, 0.4, max_order=6, max_root=np.inf)
    np.testing.assert_allclose(capped, predict_batch("ar", hist, 4, 0.4, max_order=3,
                                                     max_root=np.inf))
    assert not np.allclose(capped, predict_batch("cv", hist, 4, 0.4))
