"""ETH/UCY reading and protocol, the synthetic paper protocol, metrics, the evaluation and the
``maapf predictors`` command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maapf_mj.cli import main
from maapf_mj.errors import DataError
from maapf_mj.prediction import ade, fde, mse, predict_batch
from maapf_mj.prediction.ethucy import (DATASETS, load_dataset, read_timed_tracks, read_tracks,
                                        windows_of)
from maapf_mj.prediction.evaluate import evaluate
from maapf_mj.prediction.synthetic import FAMILIES, PaperProtocol, paper_protocol, synthetic_tracks

# Schöller et al. (RA-L 2020) constant-velocity ADE/FDE, as quoted in shared/data/README.md.
SCHOELLER_CV = {"eth": (1.08, 2.28), "hotel": (0.32, 0.61), "zara1": (0.43, 0.95),
                "zara2": (0.32, 0.72), "univ": (0.52, None)}


# --------------------------------------------------------------------------- ETH/UCY


@pytest.fixture(scope="module")
def ethucy(data_root):
    return {name: load_dataset(data_root / "ethucy", name) for name in DATASETS}


def test_constant_velocity_reproduces_the_published_figures(ethucy):
    for name, (ade_ref, fde_ref) in SCHOELLER_CV.items():
        ws = ethucy[name]
        assert ws.observed.shape[1:] == (8, 2) and ws.future.shape[1:] == (12, 2)
        pred = predict_batch("cv", ws.observed, 12, ws.dt)
        assert round(ade(pred, ws.future), 2) == ade_ref, name
        if fde_ref is not None:
            assert round(fde(pred, ws.future), 2) == fde_ref, name


def test_windows_are_consecutive_samples_of_one_pedestrian(ethucy):
    ws = ethucy["hotel"]
    full = np.concatenate([ws.observed, ws.future], axis=1)
    steps = np.linalg.norm(np.diff(full, axis=1), axis=-1)
    assert steps.max() < 2.0  # metres per 0.4 s: no jump between pedestrians or across gaps


def _write(tmp_path, text, name="t.txt"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_tracks_split_at_gaps_and_by_pedestrian(tmp_path):
    rows = [(f, 1.0, f / 10, 0.0) for f in range(0, 60, 10)]       # ped 1: 6 frames
    rows += [(f, 1.0, f / 10, 1.0) for f in range(80, 120, 10)]     # ped 1 after a gap: 4
    rows += [(f, 2.0, 0.0, f / 10) for f in range(0, 50, 10)]       # ped 2: 5
    rows += [(45.0, 2.0, 9.0, 9.0)]                                  # off-grid frame: splits
    path = _write(tmp_path, "\n".join("\t".join(map(str, r)) for r in rows) + "\n")
    lengths = sorted(len(t) for t in read_tracks(path))
    assert lengths == [1, 4, 5, 6]
    for times, xy in read_timed_tracks(path):
        assert len(times) == len(xy)
        np.testing.assert_allclose(np.diff(times), 0.4)  # consecutive frames, 0.4 s apart
    first_times, first_xy = read_timed_tracks(path)[0]
    np.testing.assert_allclose(first_times, np.arange(0, 60, 10) * 0.04)
    np.testing.assert_allclose(first_xy[:, 0], np.arange(0, 60, 10) / 10)
    assert windows_of(read_tracks(path), length=5).shape == (2 + 1, 5, 2)


def test_unparsable_file_is_a_data_error(tmp_path):
    path = _write(tmp_path, "10\t1.0\t2.0\t3.0\n20\t1.0\tabc\t3.0\n")
    with pytest.raises(DataError) as info:
        read_tracks(path)
    assert str(info.value) == f"{path}:2: expected 4 numbers 'frame ped_id x y', got '20\\t1.0\\tabc\\t3.0'"
    with pytest.raises(DataError) as info:
        read_tracks(_write(tmp_path, "\n\n", "empty.txt"))
    assert str(info.value) == f"{tmp_path / 'empty.txt'}: no track data"
    with pytest.raises(DataError) as info:
        read_tracks(tmp_path / "missing.txt")
    assert str(info.value) == f"ETH/UCY file not found: {tmp_path / 'missing.txt'}"


# --------------------------------------------------------------------------- synthetic


def test_synthetic_tracks_follow_the_paper_protocol_and_are_seeded():
    proto = PaperProtocol()
    for family in FAMILIES:
        ws = synthetic_tracks(family, 30, seed=5, noise=0.0)
        assert ws.observed.shape == (30, 16, 2) and ws.future.shape == (30, 9, 2)
        full = np.concatenate([ws.observed, ws.future], axis=1)
        assert full.min() >= 0.0 and full.max() <= proto.area
        again = synthetic_tracks(family, 30, seed=5, noise=0.0)
        np.testing.assert_array_equal(ws.observed, again.observed)
        assert not np.allclose(ws.observed, synthetic_tracks(family, 30, seed=6).observed)


def test_synthetic_families_have_their_shapes():
    def full(family):
        ws = synthetic_tracks(family, 20, noise=0.0)
        return np.concatenate([ws.observed, ws.future], axis=1)

    speed = lambda tr: np.linalg.norm(np.diff(tr, axis=1), axis=-1)
    np.testing.assert_allclose(np.diff(full("straight"), 2, axis=1), 0, atol=1e-9)
    arc = speed(full("arc"))
    np.testing.assert_allclose(arc, arc[:, :1] * np.ones_like(arc), rtol=1e-9)
    assert np.all(np.diff(speed(full("accelerating")), axis=1) > 0)
    v = np.diff(full("bouncing"), axis=1)
    reverses = np.einsum("wtd,wtd->wt", v[:, 1:], v[:, :-1]) < 0
    assert reverses.any(axis=1).mean() > 0.5


def test_measurement_noise_only_on_the_observed_part():
    clean = synthetic_tracks("arc", 10, seed=1, noise=0.0)
    noisy = synthetic_tracks("arc", 10, seed=1, noise=0.2)
    np.testing.assert_array_equal(clean.future, noisy.future)
    assert 0.1 < np.std(noisy.observed - clean.observed) < 0.3


# --------------------------------------------------------------------------- metrics, evaluate


def test_metrics_follow_their_definitions():
    truth = np.zeros((2, 3, 2))
    pred = truth.copy()
    pred[0, :, 0] = [3.0, 0.0, 6.0]  # errors 3, 0, 6
    pred[1, :, 1] = [0.0, 4.0, 8.0]  # errors 0, 4, 8
    assert mse(pred, truth) == pytest.approx((9 + 36 + 16 + 64) / 6)
    assert ade(pred, truth) == pytest.approx((3 + 6 + 4 + 8) / 6)
    assert fde(pred, truth) == pytest.approx((6 + 8) / 2)


def test_evaluation_keeps_tracks_and_scores_for_every_predictor():
    ws = paper_protocol(5, seed=2)[0]
    ev = evaluate(ws, ("ar", "cv"), online_sample=2)
    assert set(ev.predictions) == {"ar", "cv"} and ev.windows is ws
    np.testing.assert_allclose(ev.predictions["cv"], predict_batch("cv", ws.observed, 9, 1.0))
    assert ev.scores["ar"].mse == pytest.approx(mse(ev.predictions["ar"], ws.future))
    assert ev.scores["cv"].online_time_per_prediction > 0
    assert [r["predictor"] for r in ev.rows()] == ["ar", "cv"]


# --------------------------------------------------------------------------- command


def test_command_json(capsys, tmp_path, monkeypatch):
    monkeypatch.delenv("MAAPF_DATA", raising=False)
    assert main(["predictors", "--synthetic", "--tracks", "4", "--predictors", "cv,kf",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    names = {(r["dataset"], r["predictor"]) for r in doc["results"]}
    assert names == {(f"paper-{f}", p) for f in (*FAMILIES, "all") for p in ("cv", "kf")}
    assert doc["protocol"]["synthetic"]["tracks_per_family"] == 4


def test_command_table_and_figures(capsys, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.delenv("MAAPF_DATA", raising=False)
    assert main(["predictors", "--tracks", "3", "--predictors", "ar,cv",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:3] == ["dataset", "predictor", "windows"]
    assert len(out.splitlines()) == 2 + 6 * 2
    files = {p.name for p in tmp_path.iterdir()}
    assert {"results.json", "errors_and_times.png", "tracks_paper-arc.png"} <= files


@pytest.mark.parametrize(("argv", "message"), [
    (["--data", "/nonexistent/maapf"], "maapf: error: data directory not found: "
                                       "/nonexistent/maapf/ethucy"),
    (["--synthetic", "--predictors", "ar,lstm"],
     "maapf: error: unknown predictor 'lstm' (choose from ar, kf, pf, cv)"),
    (["--synthetic", "--measurement-noise", "0"],
     "maapf: error: measurement_noise must be > 0 m, got 0.0"),
])
def test_command_errors_are_one_line_exit_2(capsys, argv, message):
    assert main(["predictors", *argv]) == 2
    err = capsys.readouterr().err
    assert err == message + "\n"


def test_command_bad_data_file_is_one_line(capsys, tmp_path):
    (tmp_path / "ethucy").mkdir()
    (tmp_path / "ethucy" / "biwi_eth.txt").write_text("not a number\n")
    assert main(["predictors", "--data", str(tmp_path), "--datasets", "eth"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"maapf: error: {tmp_path / 'ethucy' / 'biwi_eth.txt'}:1: expected 4 numbers "
                   f"'frame ped_id x y', got 'not a number'"]
