"""The robot's shape, logged once under ``world/robot/geoms`` in the robot's base frame; the
logger moves it with one ``Transform3D`` per tick on ``world/robot``.

For the MuJoCo robot the shapes are its own geoms (box, cylinder, sphere, capsule, ellipsoid,
mesh) posed relative to the base body at the model's reference configuration; the point robot
is a cylinder of its footprint radius with a heading arrow.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import rerun as rr

from maapf_mj.viz import entities as E
from maapf_mj.viz.style import COLORS

VISIBLE_GROUP = 2
"""Highest geom group drawn by default (MuJoCo's viewer shows groups 0, 1, 2)."""
POINT_ROBOT_HEIGHT = 0.3
"""m: drawn height of the point robot's cylinder."""


@dataclass(frozen=True)
class GeomShape:
    """One robot geom in the base frame: ``pos`` (m), ``quat`` (w, x, y, z), MuJoCo ``size``."""

    name: str
    kind: str
    pos: np.ndarray
    quat: np.ndarray
    size: np.ndarray
    rgba: np.ndarray
    """(4,) uint8."""
    vertices: np.ndarray | None = None
    """(V, 3) mesh vertices in the geom frame (meshes only)."""
    faces: np.ndarray | None = None
    """(F, 3) triangle indices (meshes only)."""


_KINDS = {
    mujoco.mjtGeom.mjGEOM_BOX: "box",
    mujoco.mjtGeom.mjGEOM_CYLINDER: "cylinder",
    mujoco.mjtGeom.mjGEOM_SPHERE: "sphere",
    mujoco.mjtGeom.mjGEOM_CAPSULE: "capsule",
    mujoco.mjtGeom.mjGEOM_ELLIPSOID: "ellipsoid",
    mujoco.mjtGeom.mjGEOM_MESH: "mesh",
}
_DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0], dtype=np.float32)


def base_body(model: mujoco.MjModel, geom_ids: Sequence[int]) -> int:
    """The body whose pose ``TickState.robot_xyz/robot_quat`` report: the geoms' root body."""
    return int(model.body_rootid[model.geom_bodyid[int(geom_ids[0])]])


def robot_shapes(model: mujoco.MjModel, geom_ids: Sequence[int],
                 base: int | None = None) -> tuple[GeomShape, ...]:
    """The geoms ``geom_ids`` posed in the frame of body ``base`` at ``qpos0``.

    Only the geoms MuJoCo's viewer shows by default (groups 0–2, i.e. the visual geoms in
    Menagerie's convention) are kept when there are any; planes and heightfields are skipped.
    """
    ids = [int(g) for g in geom_ids]
    visible = [g for g in ids if model.geom_group[g] <= VISIBLE_GROUP]
    ids = visible or ids
    if not ids:
        return ()
    base = base_body(model, ids) if base is None else base
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    rb = data.xmat[base].reshape(3, 3)
    pb = data.xpos[base]
    shapes, taken = [], set()
    for g in ids:
        kind = _KINDS.get(int(model.geom_type[g]))
        if kind is None:
            continue
        rot = rb.T @ data.geom_xmat[g].reshape(3, 3)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, rot.ravel())
        name = (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").rsplit("/", 1)[-1]
        name = name if name and name not in taken else f"geom{g}"
        taken.add(name)
        vertices = faces = None
        if kind == "mesh":
            m = int(model.geom_dataid[g])
            v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
            f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
            vertices = np.array(model.mesh_vert[v0:v0 + nv], dtype=np.float32)
            faces = np.array(model.mesh_face[f0:f0 + nf], dtype=np.uint32)
        shapes.append(GeomShape(
            name=name, kind=kind, pos=rb.T @ (data.geom_xpos[g] - pb), quat=quat,
            size=np.array(model.geom_size[g]), rgba=_geom_rgba(model, g),
            vertices=vertices, faces=faces))
    return tuple(shapes)


def _geom_rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    rgba = np.array(model.geom_rgba[g], dtype=np.float32)
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.allclose(rgba, _DEFAULT_RGBA):
        rgba = np.array(model.mat_rgba[mat], dtype=np.float32)
    return (np.clip(rgba, 0, 1) * 255).round().astype(np.uint8)


def shape_archetype(shape: GeomShape) -> rr.AsComponents:
    """The rerun primitive of one geom, in the geom's own frame."""
    s, color = shape.size, shape.rgba
    if shape.kind == "box":
        return rr.Boxes3D(half_sizes=[s[:3]], colors=[color], fill_mode="solid")
    if shape.kind == "cylinder":  # MuJoCo: radius, half-length along z; rerun: centred along z
        return rr.Cylinders3D(radii=[s[0]], lengths=[2 * s[1]], colors=[color], fill_mode="solid")
    if shape.kind == "capsule":  # rerun capsules start at the origin and extend along +z
        return rr.Capsules3D(radii=[s[0]], lengths=[2 * s[1]], translations=[[0, 0, -s[1]]],
                             colors=[color])
    if shape.kind == "sphere":
        return rr.Ellipsoids3D(half_sizes=[[s[0]] * 3], colors=[color], fill_mode="solid")
    if shape.kind == "ellipsoid":
        return rr.Ellipsoids3D(half_sizes=[s[:3]], colors=[color], fill_mode="solid")
    return rr.Mesh3D(vertex_positions=shape.vertices, triangle_indices=shape.faces,
                     albedo_factor=color)


def log_robot_shapes(rec: rr.RecordingStream, shapes: Sequence[GeomShape]) -> None:
    """Each geom at ``world/robot/geoms/<name>``: a static pose and its primitive."""
    for shape in shapes:
        path = f"{E.ROBOT_GEOMS}/{rr.escape_entity_path_part(shape.name)}"
        w, x, y, z = shape.quat
        rec.log(path, rr.Transform3D(translation=shape.pos, quaternion=rr.Quaternion(xyzw=[x, y, z, w])),
                shape_archetype(shape), static=True)


def log_point_robot(rec: rr.RecordingStream, radius: float) -> None:
    """The point robot: its footprint as a cylinder and an arrow along its heading (+x)."""
    rec.log(f"{E.ROBOT_GEOMS}/body", rr.Cylinders3D(
        radii=[radius], lengths=[POINT_ROBOT_HEIGHT], centers=[[0, 0, POINT_ROBOT_HEIGHT / 2]],
        colors=[COLORS["robot"]], fill_mode="solid"), static=True)
    rec.log(f"{E.ROBOT_GEOMS}/heading", rr.Arrows3D(
        origins=[[0, 0, POINT_ROBOT_HEIGHT]], vectors=[[1.5 * radius, 0, 0]],
        colors=[COLORS["robot"]]), static=True)
