"""The rerun logger, fed a synthetic episode and read back from the file with RrdReader."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from maapf_mj.episode import EpisodeStart, EpisodeSummary, Event, ScoredPrediction, TickState
from maapf_mj.local.apf import FieldForces
from maapf_mj.local.navigator import NavOutput
from maapf_mj.methods import METHODS
from maapf_mj.scenario import parse_scenario
from maapf_mj.viz.blueprint import episode_blueprint
from maapf_mj.viz.columns import arrow_component
from maapf_mj.viz.logger import RerunLogger
from maapf_mj.viz.options import add_rerun_args
from maapf_mj.viz.stream import open_recording
from maapf_mj.viz import entities as E
from maapf_mj.viz.readback import read_rows, verify

DT = 0.02
N = 120
LOCAL = range(40, 80)
SCAN_EVERY = 5
OFFSET = 0.5
"""m: the ``cv`` predictions in the synthetic episode are the truth shifted this far in y."""


@pytest.fixture(scope="module")
def scenario():
    return parse_scenario({
        "name": "viz", "start": [1.0, 1.0], "goal": [8.0, 8.0],
        "map": {"rows": 10, "cols": 10, "terrain": {"kind": "hills", "amplitude": 1.0, "seed": 1},
                "obstacles": {"cylinders": [[5.0, 2.0], [3.0, 6.0, 0.5]]}},
        "prediction": {"dt": 0.1, "horizon": 5},
        "movers": [{"name": "walker", "radius": 0.3,
                    "motion": {"kind": "linear", "start": [6.0, 6.0], "velocity": [-0.3, 0.1]}}],
    })


GLOBAL_PATH = np.array([[1.0, 1.0], [4.0, 4.0], [8.0, 8.0]])


def synthetic_ticks(scenario) -> list[TickState]:
    """A robot driving diagonally, a local-planning window, scans every 5 ticks with a perfect
    ``ar`` and an offset ``cv`` prediction, two collisions."""
    mover = scenario.movers[0]
    dtp, H = scenario.prediction.dt, scenario.prediction.horizon
    ticks, preds = [], {}
    for k in range(N):
        t = k * DT
        xy = np.array([1.0 + 0.03 * k, 1.0 + 0.02 * k])
        local = k in LOCAL
        scored = ()
        if k % SCAN_EVERY == 0:
            times = t + dtp * np.arange(1, H + 1)
            future = mover.position(times)
            preds = {"ar": {mover.name: future}, "cv": {mover.name: future + [0.0, OFFSET]}}
            scored = tuple(ScoredPrediction(p, mover.name, times, by[mover.name], future,
                                            float(np.hypot(*(by[mover.name] - future).T).mean()),
                                            float(np.hypot(*(by[mover.name] - future)[-1])))
                           for p, by in preds.items())
        events = [Event(t, "collision", "hit walker", mover.name)] if k in (50, 70) else []
        if k == 0:
            events.append(Event(t, "detected", "walker in range", mover.name))
        ticks.append(TickState(
            step=k, t=t, robot_xyz=np.array([*xy, float(scenario.terrain.height_at(*xy))]),
            robot_yaw=0.6, robot_quat=np.array([np.cos(0.3), 0.0, 0.0, np.sin(0.3)]),
            speed=0.5 + 0.001 * k, movers_xy={mover.name: mover.position(t)},
            detections={mover.name: mover.position(t)} if k % SCAN_EVERY == 0 else {},
            nav=NavOutput(
                mode="local" if local else "global",
                reference_path=np.array([[1.0, 1.0], [4.0, 4.0], [8.0, 8.0]]),
                local_goal=np.array([4.0, 4.0]) if local else None,
                local_path=np.array([[2.0, 1.8], [3.0, 3.2], [4.0, 4.0]]) if local else None,
                local_obstacles=np.array([[5.0, 2.0, 0.35], [4.5, 4.0, 0.3]]) if local else None,
                forces=FieldForces(np.array([1.0, 0.5]), np.array([-0.2, 0.1 * k]),
                                   np.array([0.8, 0.5 + 0.1 * k])) if local else None,
                predictions=preds, events=tuple(events)),
            clearance=1.0 - 0.001 * k, cross_track_error=0.01 * k,
            planner_time=1e-4, events=tuple(events), scored=scored))
    return ticks


@pytest.fixture(scope="module")
def recorded(scenario, tmp_path_factory):
    path = tmp_path_factory.mktemp("viz") / "episode.rrd"
    parser = argparse.ArgumentParser()
    add_rerun_args(parser)
    args = parser.parse_args(["--rrd", str(path)])
    ticks = synthetic_ticks(scenario)
    summary = EpisodeSummary(scenario="viz", robot="point", method="maapf", predictor="ar", seed=0,
                             outcome="collided", end="timeout", time=N * DT, path_length=4.0,
                             collisions=2, min_clearance=0.1, local_plans=1,
                             final_xy=tuple(ticks[-1].robot_xyz[:2]), cruise_speed=0.5)
    with open_recording(args, name="viz", blueprint=episode_blueprint()) as recording:
        logger = RerunLogger(recording.stream)
        logger.on_start(EpisodeStart(scenario=scenario, plant="point", method=METHODS["maapf"],
                                     predictor="ar", seed=0, global_path=GLOBAL_PATH))
        for tick in ticks:
            logger.on_tick(tick)
        logger.on_end(summary)
    static, temporal = read_rows(path)
    return path, ticks, static, temporal


def test_file_verifies_and_carries_the_blueprint(recorded):
    path = recorded[0]
    ok, message = verify(path)
    assert ok, message
    reader = RrdReader(str(path))
    [blueprint] = reader.blueprints()
    views, overrides = {}, set()
    for chunk in reader.store(store=blueprint).stream():
        row = chunk.to_record_batch().to_pydict()
        names = [k for k in row if k.endswith(":display_name")]
        if names:
            origin = [k for k in row if k.endswith(":space_origin")]
            views[row[names[0]][0][0]] = row[origin[0]][0][0] if origin else None
        if "/overrides/" in chunk.entity_path:
            overrides.add(chunk.entity_path.split("/overrides/")[1].removesuffix("/visualizers"))
    assert views["Scene"] == "world" and views["Events"] == E.EVENTS
    assert views["Local map (top view)"] == E.TOP
    assert {f"Prediction: {p}" for p in ("ar", "kf", "pf", "cv")} <= views.keys()
    assert {"Motion", "Planner time (s)", "Prediction error (m)"} <= views.keys()
    # trails accumulate up to the cursor, in 3D and in the top view
    assert overrides == {E.ROBOT_TRAIL, E.MOVER_TRAILS, E.TOP_ROBOT_TRAIL}


def test_every_static_entity_is_present(recorded):
    static = recorded[2]
    for path in (E.TERRAIN, E.OBSTACLES, E.START, E.GOAL, E.GLOBAL_PATH,
                 f"{E.ROBOT_GEOMS}/body", E.DETECTION_RADIUS, E.TOP_OBSTACLES, E.MOVERS,
                 E.TOP_DETECTION, E.TOP_ROBOT):
        assert path in static, path
    radii = static[E.OBSTACLES][0]["Cylinders3D:radii"]
    assert radii == pytest.approx([0.35, 0.5])


PER_TICK = (E.ROBOT, E.MOVERS, E.ROBOT_TRAIL, E.MOVER_TRAILS, E.SPEED, E.CLEARANCE,
            E.CROSS_TRACK, E.PLANNER_TIME, E.TOP_ROBOT, E.TOP_DETECTION, E.TOP_MOVERS)


@pytest.mark.parametrize("path", PER_TICK)
def test_per_tick_entities_have_one_row_per_tick(recorded, path):
    ticks, temporal = recorded[1], recorded[3]
    rows = temporal[path]
    assert [r["step"] for r in rows] == [t.step for t in ticks]
    assert [r["sim_time"] for r in rows] == pytest.approx([t.t for t in ticks])


def test_robot_and_scalars_match_the_ticks(recorded, scenario):
    ticks, temporal = recorded[1], recorded[3]
    translations = np.array([r["Transform3D:translation"][0] for r in temporal[E.ROBOT]])
    np.testing.assert_allclose(translations, [t.robot_xyz for t in ticks], atol=1e-5)
    quat = temporal[E.ROBOT][-1]["Transform3D:quaternion"][0]
    np.testing.assert_allclose(quat, [0, 0, np.sin(0.3), np.cos(0.3)], atol=1e-6)  # xyzw
    movers = np.array([r["Cylinders3D:centers"][0] for r in temporal[E.MOVERS]])
    np.testing.assert_allclose(movers[:, :2], [t.movers_xy["walker"] for t in ticks], atol=1e-5)
    ground = scenario.terrain.height_at(movers[:, 0], movers[:, 1])
    np.testing.assert_allclose(movers[:, 2], ground + scenario.movers[0].height / 2, atol=1e-5)
    trail = np.array([r["LineStrips3D:strips"][0][1] for r in temporal[E.MOVER_TRAILS]])
    np.testing.assert_allclose(trail[:, 2], ground + 0.05, atol=1e-5)  # just above the ground
    speeds = [r["Scalars:scalars"][0] for r in temporal[E.SPEED]]
    assert speeds == pytest.approx([t.speed for t in ticks])


def test_trails_are_incremental_segments(recorded):
    ticks, temporal = recorded[1], recorded[3]
    segments = [np.array(r["LineStrips3D:strips"][0]) for r in temporal[E.ROBOT_TRAIL]]
    assert all(len(s) == 2 for s in segments)
    for prev, seg, tick in zip(segments, segments[1:], ticks[1:]):
        np.testing.assert_allclose(seg[0], prev[1], atol=1e-6)  # each segment starts where the last ended
        np.testing.assert_allclose(seg[1][:2], tick.robot_xyz[:2], atol=1e-5)


def test_local_plan_entities_log_on_change(recorded):
    temporal = recorded[3]
    # empty before the window, the path during it, empty again after it
    for path in (E.LOCAL_PATH, E.LOCAL_GOAL, E.LOCAL_OBSTACLES, E.TOP_LOCAL_MAP, E.TOP_LOCAL_PATH):
        assert [r["step"] for r in temporal[path]] == [0, LOCAL.start, LOCAL.stop], path
    strips = temporal[E.TOP_LOCAL_PATH][1]["LineStrips2D:strips"]
    np.testing.assert_allclose(strips[0], [[2.0, 1.8], [3.0, 3.2], [4.0, 4.0]], atol=1e-6)
    assert temporal[E.TOP_LOCAL_MAP][2]["Ellipses2D:centers"] == []
    # forces change every tick of the window, then disappear once
    forces = temporal[E.FORCES]
    assert [r["step"] for r in forces] == [*LOCAL, LOCAL.stop]
    k = LOCAL.start + 3
    vectors = np.array(forces[3]["Arrows3D:vectors"])
    np.testing.assert_allclose(vectors[:, :2] / 0.5, [[1.0, 0.5], [-0.2, 0.1 * k], [0.8, 0.5 + 0.1 * k]], atol=1e-6)
    assert forces[-1]["Arrows3D:vectors"] == []


def test_events_and_collisions(recorded):
    temporal = recorded[3]
    texts = [r["TextLog:text"][0] for r in temporal[E.EVENTS]]
    assert sum(t.startswith("[collision]") for t in texts) == 2
    assert texts[0] == "[detected] walker: walker in range"
    assert texts[-1].startswith("[summary] collided")
    levels = {r["TextLog:text"][0]: r["TextLog:level"][0] for r in temporal[E.EVENTS]}
    assert levels["[collision] walker: hit walker"] == "ERROR"


def test_predictions_side_by_side_with_true_future(recorded, scenario):
    ticks, temporal = recorded[1], recorded[3]
    scans = [t.step for t in ticks if t.step % SCAN_EVERY == 0]
    for p in ("ar", "cv"):
        assert [r["step"] for r in temporal[E.prediction(p)]] == scans
        assert [r["step"] for r in temporal[E.prediction(p, top=True)]] == scans
        assert temporal[E.prediction(p)][0]["LineStrips3D:labels"] == ["walker"]
    dtp, H = scenario.prediction.dt, scenario.prediction.horizon
    t_end = ticks[-1].t
    resolved = [s for s in scans if s * DT + H * dtp <= t_end + 1e-9]
    truth = temporal[E.true_future("walker", top=True)]
    assert [r["step"] for r in temporal[E.true_future("walker")]] == resolved
    assert [r["step"] for r in truth] == resolved
    mover = scenario.movers[0]
    for row in truth:
        expected = mover.position(row["sim_time"] + dtp * np.arange(1, H + 1))
        np.testing.assert_allclose(row["LineStrips2D:strips"][0], expected, atol=1e-5)
    ar = [r["Scalars:scalars"][0] for r in temporal[E.prediction_error("ar")]]
    cv = [r["Scalars:scalars"][0] for r in temporal[E.prediction_error("cv")]]
    assert len(ar) == len(cv) == len(resolved)
    assert max(ar) < 1e-6 and cv == pytest.approx([OFFSET] * len(cv))


def test_terrain_mesh_is_the_heightfield(recorded, scenario):
    mesh = recorded[2][E.TERRAIN][0]
    vertices = np.array(mesh["Mesh3D:vertex_positions"])
    rows, cols = scenario.terrain.shape
    assert len(vertices) == rows * cols
    assert len(mesh["Mesh3D:triangle_indices"]) == 2 * (rows - 1) * (cols - 1)
    np.testing.assert_allclose(vertices[:, 2], scenario.terrain.heights.ravel(), atol=1e-6)
    np.testing.assert_allclose(vertices[cols + 2, :2], [2.0, 1.0])  # node (1, 2): x = col, y = row
    normals = np.array(mesh["Mesh3D:vertex_normals"])
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    assert (normals[:, 2] > 0).all()  # facing up
    # each triangle's vertex normals lean the way its face does
    tris = np.array(mesh["Mesh3D:triangle_indices"])
    a, b, c = vertices[tris[:, 0]], vertices[tris[:, 1]], vertices[tris[:, 2]]
    face = np.cross(b - a, c - a)
    assert (face[:, 2] > 0).all()  # counter-clockwise seen from above
    assert (np.einsum("ij,ij->i", face, normals[tris].mean(axis=1)) > 0).all()
    colors = np.array(mesh["Mesh3D:vertex_colors"], dtype=np.uint64)
    assert len(colors) == len(vertices)
    lo, hi = np.argmin(vertices[:, 2]), np.argmax(vertices[:, 2])
    assert colors[lo] != colors[hi]


def test_no_options_means_no_recording():
    parser = argparse.ArgumentParser()
    add_rerun_args(parser)
    assert open_recording(parser.parse_args([]), name="x") is None


@pytest.mark.parametrize("archetype, name, shape", [
    (rr.Scalars, "scalars", ()), (rr.Points2D, "positions", (2,)), (rr.Points3D, "positions", (3,)),
    (rr.Transform3D, "translation", (3,)), (rr.Transform3D, "quaternion", (4,)),
    (rr.Ellipses2D, "half_sizes", (2,)), (rr.Cylinders3D, "radii", ()),
    (rr.Arrows3D, "vectors", (3,)), (rr.LineStrips2D, "strips", (2, 2)),
    (rr.LineStrips3D, "strips", (5, 3)),
])
@pytest.mark.parametrize("n", [0, 1, 7])
def test_float_components_become_the_arrow_arrays_rerun_builds(archetype, name, shape, n):
    """The direct path of :func:`send_rows` gives what rerun's own converters give."""
    value = np.random.default_rng(n).normal(size=(n, *shape))
    descriptor, batch = arrow_component(archetype, name, value)
    (reference,) = [c for c in archetype.columns(**{name: value})
                    if c.component_descriptor() == descriptor]
    expected = reference.component_batch.as_arrow_array()
    assert batch.as_arrow_array().type == expected.type
    assert batch.as_arrow_array().equals(expected)


@pytest.mark.parametrize("archetype, d", [(rr.LineStrips3D, 3), (rr.LineStrips2D, 2)])
def test_strips_of_different_lengths_become_the_arrow_array_rerun_builds(archetype, d):
    strips = [np.random.default_rng(k).normal(size=(k, d)) for k in (2, 5, 1, 3)]
    descriptor, batch = arrow_component(archetype, "strips", strips)
    (reference,) = [c for c in archetype.columns(strips=strips)
                    if c.component_descriptor() == descriptor]
    assert batch.as_arrow_array().equals(reference.component_batch.as_arrow_array())


def test_strings_and_other_values_go_through_rerun():
    assert arrow_component(rr.Points2D, "labels", ["a", "b"]) is None
    assert arrow_component(rr.LineStrips3D, "strips", []) is None
    assert arrow_component(rr.Points2D, "positions", [np.zeros((2, 2))]) is None
    assert arrow_component(rr.Points2D, "positions", np.zeros((2, 2), dtype=np.int64)) is None
