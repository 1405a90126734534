"""``maapf predictors --rrd``: observed, true and predicted tracks read back from the file agree
with the comparison the command printed."""

from __future__ import annotations

import json

import numpy as np
import pytest
from rerun.chunk import RrdReader

from maapf_mj.cli import main
from maapf_mj.viz.predictors import dataset_path
from maapf_mj.viz.readback import read_rows, verify


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    path = tmp_path_factory.mktemp("pred") / "predictors.rrd"
    with pytest.MonkeyPatch.context() as mp:
        out = []
        mp.setattr("sys.stdout", type("Out", (), {"write": lambda self, s: out.append(s) or len(s),
                                                  "flush": lambda self: None})())
        assert main(["predictors", "--synthetic", "--tracks", "4", "--predictors", "ar,kf,cv",
                     "--json", "--rrd", str(path)]) == 0
    return path, json.loads("".join(out)), *read_rows(path)


def test_file_verifies_with_a_blueprint(comparison):
    path = comparison[0]
    assert verify(path)[0]
    assert [b.kind for b in RrdReader(str(path)).blueprints()] == ["blueprint"]


def test_tracks_and_errors_match_the_printed_scores(comparison):
    _, document, _, temporal = comparison
    results = document["results"]
    assert {r["predictor"] for r in results} == {"ar", "kf", "cv"}
    for row in results:
        base = dataset_path(row["dataset"])
        observed = temporal[f"{base}/observed"]
        true = temporal[f"{base}/true"]
        predicted = temporal[f"{base}/predicted/{row['predictor']}"]
        n = row["n_windows"]
        for rows in (observed, true, predicted):
            assert [r["window"] for r in rows] == list(range(n))
        for o, t, p in zip(observed, true, predicted):
            start = o["LineStrips2D:strips"][0][-1]  # the last observed point
            assert t["LineStrips2D:strips"][0][0] == start and p["LineStrips2D:strips"][0][0] == start
        # the logged tracks reproduce the printed ADE and FDE
        future = np.array([t["LineStrips2D:strips"][0][1:] for t in true])
        guess = np.array([p["LineStrips2D:strips"][0][1:] for p in predicted])
        err = np.hypot(*(guess - future).transpose(2, 0, 1))
        assert err.mean() == pytest.approx(row["ade"], rel=1e-5)
        assert err[:, -1].mean() == pytest.approx(row["fde"], rel=1e-5)
        ade = [r["Scalars:scalars"][0] for r in temporal[f"{base}/error/{row['predictor']}"]]
        assert np.mean(ade) == pytest.approx(row["ade"], rel=1e-5)


def test_unwritable_rrd_fails_before_the_comparison(tmp_path, capsys):
    assert main(["predictors", "--synthetic", "--tracks", "2", "--rrd", str(tmp_path)]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err == f"maapf: error: cannot write recording {tmp_path}: it is a directory\n"
