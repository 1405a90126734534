"""The static part of a recording: terrain, obstacles, start and goal, planned paths.

Each ``log_*`` function writes one entity (see :mod:`maapf_mj.viz.entities`) as static data.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from maapf_mj.gridmap import Cylinder
from maapf_mj.terrain import Terrain
from maapf_mj.viz import entities as E
from maapf_mj.viz.style import (COLORS, LIFT, OBSTACLE_HEIGHT, PATH_RADIUS, height_colors)


def terrain_mesh(terrain: Terrain) -> rr.Mesh3D:
    """The heightfield as a triangle mesh on its nodes, vertices coloured by height, with the
    surface normals of the heightfield (for shading)."""
    rows, cols = terrain.shape
    r, c = np.mgrid[0:rows, 0:cols]
    z = terrain.heights
    vertices = np.stack([c * terrain.spacing, r * terrain.spacing, z], axis=-1).reshape(-1, 3)
    idx = (r * cols + c)[:-1, :-1].ravel()
    # two counter-clockwise triangles per cell, seen from above
    tris = np.concatenate([
        np.stack([idx, idx + 1, idx + cols + 1], axis=1),
        np.stack([idx, idx + cols + 1, idx + cols], axis=1),
    ])
    dz_dy, dz_dx = np.gradient(z, terrain.spacing)
    normals = np.stack([-dz_dx, -dz_dy, np.ones_like(z)], axis=-1).reshape(-1, 3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return rr.Mesh3D(vertex_positions=vertices.astype(np.float32),
                     triangle_indices=tris.astype(np.uint32),
                     vertex_normals=normals.astype(np.float32),
                     vertex_colors=height_colors(z.ravel()))


def log_terrain(rec: rr.RecordingStream, terrain: Terrain) -> None:
    rec.log(E.TERRAIN, terrain_mesh(terrain), static=True)


def log_obstacles(rec: rr.RecordingStream, terrain: Terrain, obstacles: Sequence[Cylinder]) -> None:
    """Static cylinders standing on the terrain (3D) and their footprints (top view)."""
    xyr = np.array([(o.x, o.y, o.radius) for o in obstacles], dtype=np.float64).reshape(-1, 3)
    ground = terrain.height_at(xyr[:, 0], xyr[:, 1])
    centers = np.column_stack([xyr[:, :2], ground + OBSTACLE_HEIGHT / 2])
    rec.log(E.OBSTACLES, rr.Cylinders3D(
        centers=centers, radii=xyr[:, 2], lengths=np.full(len(xyr), OBSTACLE_HEIGHT),
        colors=COLORS["obstacle"], fill_mode="solid"), static=True)
    rec.log(E.TOP_OBSTACLES, rr.Ellipses2D(
        centers=xyr[:, :2], half_sizes=np.repeat(xyr[:, 2:3], 2, axis=1),
        colors=COLORS["obstacle"]), static=True)


def log_endpoints(rec: rr.RecordingStream, terrain: Terrain, start: Sequence[float],
                  goal: Sequence[float]) -> None:
    for path, xy, label in ((E.START, start, "start"), (E.GOAL, goal, "goal")):
        z = float(terrain.height_at(xy[0], xy[1])) + LIFT
        rec.log(path, rr.Points3D([[xy[0], xy[1], z]], radii=0.25, colors=COLORS[label],
                                  labels=label), static=True)


def log_path(rec: rr.RecordingStream, path: str, xyz: np.ndarray, *, label: str,
             color: str) -> None:
    """A planned path ``(K, 3)`` (m), drawn just above the ground."""
    pts = np.asarray(xyz, dtype=np.float64) + [0.0, 0.0, LIFT]
    rec.log(path, rr.LineStrips3D([pts], radii=PATH_RADIUS, colors=COLORS[color], labels=label),
            static=True)
