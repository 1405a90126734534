"""The robot's geoms from an MjModel: poses in the base frame and the logged primitives."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import rerun as rr

from maapf_mj.viz import entities as E
from maapf_mj.viz.readback import read_rows
from maapf_mj.viz.robot import base_body, log_robot_shapes, robot_shapes

TETRA = [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]


def _model() -> tuple[mujoco.MjModel, list[int]]:
    """A free base at (1, 2, 0.3) yawed 90°, with one geom of each kind (and a collision twin)."""
    spec = mujoco.MjSpec()
    spec.add_mesh(name="tetra", uservert=np.ravel(TETRA).tolist())
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    base = spec.worldbody.add_body(name="base", pos=[1, 2, 0.3], quat=[np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    base.add_freejoint()
    G = mujoco.mjtGeom
    base.add_geom(name="box", type=G.mjGEOM_BOX, size=[0.2, 0.1, 0.05], pos=[0.1, 0, 0], rgba=[1, 0, 0, 1])
    base.add_geom(name="box_collision", type=G.mjGEOM_BOX, size=[0.2, 0.1, 0.05], pos=[0.1, 0, 0], group=3)
    base.add_geom(name="sphere", type=G.mjGEOM_SPHERE, size=[0.05, 0, 0], pos=[0, 0, 0.2])
    base.add_geom(name="capsule", type=G.mjGEOM_CAPSULE, size=[0.02, 0.1, 0], pos=[-0.1, 0, 0])
    base.add_geom(name="mesh", type=G.mjGEOM_MESH, meshname="tetra", pos=[0, 0, 0.3])
    wheel = base.add_body(name="wheel", pos=[0, 0.15, 0])
    wheel.add_joint(type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
    wheel.add_geom(name="wheel", type=G.mjGEOM_CYLINDER, size=[0.07, 0.02, 0],
                   quat=[np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0])
    model = spec.compile()
    robot = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    return model, robot


def test_shapes_are_posed_in_the_base_frame():
    model, geoms = _model()
    assert model.body(base_body(model, geoms)).name == "base"
    shapes = {s.name: s for s in robot_shapes(model, geoms)}
    assert set(shapes) == {"box", "sphere", "capsule", "mesh", "wheel"}  # the group-3 twin is not drawn
    np.testing.assert_allclose(shapes["box"].pos, [0.1, 0, 0], atol=1e-9)  # not rotated by the base's yaw
    np.testing.assert_allclose(shapes["box"].quat, [1, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(shapes["wheel"].pos, [0, 0.15, 0], atol=1e-9)
    np.testing.assert_allclose(np.abs(shapes["wheel"].quat), [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0], atol=1e-9)
    assert shapes["box"].kind == "box" and list(shapes["box"].rgba) == [255, 0, 0, 255]
    mesh = shapes["mesh"]
    assert mesh.vertices.shape == (4, 3) and mesh.faces.shape[1] == 3
    # the mesh's vertices in the base frame are the user's tetrahedron lifted by the geom offset
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, mesh.quat)
    world = mesh.vertices @ rot.reshape(3, 3).T + mesh.pos
    np.testing.assert_allclose(np.sort(world, axis=0), np.sort(np.array(TETRA) + [0, 0, 0.3], axis=0), atol=1e-6)


def test_logged_geoms_read_back(tmp_path):
    model, geoms = _model()
    path = tmp_path / "robot.rrd"
    rec = rr.RecordingStream("maapf")
    rec.save(str(path))
    log_robot_shapes(rec, robot_shapes(model, geoms))
    rec.disconnect()
    static, _ = read_rows(path)
    box = static[f"{E.ROBOT_GEOMS}/box"]
    merged = {k: v for row in box for k, v in row.items()}
    assert merged["Boxes3D:half_sizes"] == [pytest.approx([0.2, 0.1, 0.05])]
    assert merged["Transform3D:translation"] == [pytest.approx([0.1, 0, 0])]
    capsule = {k: v for row in static[f"{E.ROBOT_GEOMS}/capsule"] for k, v in row.items()}
    assert capsule["Capsules3D:lengths"] == [pytest.approx(0.2)]
    assert capsule["Capsules3D:translations"] == [pytest.approx([0, 0, -0.1])]  # centred like MuJoCo's
    wheel = {k: v for row in static[f"{E.ROBOT_GEOMS}/wheel"] for k, v in row.items()}
    assert wheel["Cylinders3D:lengths"] == [pytest.approx(0.04)]
    assert f"{E.ROBOT_GEOMS}/mesh" in static and f"{E.ROBOT_GEOMS}/sphere" in static
