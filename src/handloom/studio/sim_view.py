"""A MuJoCo model drawn in the Studio's 3D view and posed frame by frame.

Each body's meshes are sent once, under a frame node of its own; a frame of a trial (or of a
log) then moves only those frame nodes, in one batch, so a played frame costs a pose per body
and a colour list per body's sensing points, never a mesh. The sensing points are the model's
touch sites, small dots fixed to their bodies and coloured by their channel's pressure.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.sim.hand import TOUCH_NAME

if TYPE_CHECKING:
    import viser

DRAWN_GROUPS = (0, 1, 2)  # the scene's objects and the hand's visual meshes (3: hulls, 4: wraps)
HAND_OPACITY = 0.7  # the sensing points show through the fingers from any side
HAND_COLOUR = (200, 202, 210)  # grey: the pressure's colours stand out on it
POINT_SIZE = 0.005  # m: about a touch site's footprint
PLANE_HALF = 0.3  # m: an infinite plane is drawn this far each way
# Pressure as a fraction of the threshold → colour: blue at rest, yellow half way, red at it.
STOPS = np.array([0.0, 0.5, 1.0])
STOP_COLOURS = np.array([[60, 110, 200], [240, 200, 40], [220, 30, 30]], dtype=np.float64)


def pressure_colours(values: NDArray[np.float64], threshold: float) -> NDArray[np.uint8]:
    """Each value's colour (RGB, 0–255): blue at 0, yellow at half ``threshold``, red at it."""
    u = np.clip(np.asarray(values, dtype=np.float64) / max(threshold, 1e-9), 0.0, 1.0)
    rgb = [np.interp(u, STOPS, STOP_COLOURS[:, k]) for k in range(3)]
    return np.stack(rgb, axis=-1).round().astype(np.uint8).reshape(-1, 3)


def _primitive(kind: int, size: NDArray[np.float64]) -> Any:
    """A trimesh of a MuJoCo primitive geom of ``size`` (None for a kind not drawn)."""
    geom = mujoco.mjtGeom
    if kind == geom.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=float(size[0]))
    if kind == geom.mjGEOM_ELLIPSOID:
        ball = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        ball.vertices *= size[:3]
        return ball
    if kind == geom.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size[:3])
    if kind == geom.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=float(size[0]), height=2 * float(size[1]))
    if kind == geom.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * float(size[1]), radius=float(size[0]))
    if kind == geom.mjGEOM_PLANE:
        half = [float(s) if s > 0 else PLANE_HALF for s in size[:2]]
        slab = trimesh.creation.box(extents=[2 * half[0], 2 * half[1], 0.002])
        slab.apply_translation([0, 0, -0.001])  # its top is the plane
        return slab
    return None


def geom_mesh(
    model: mujoco.MjModel, g: int
) -> tuple[NDArray[np.float32], NDArray[np.uint32]] | None:
    """Geom ``g``'s surface in its own frame (vertices, faces), or None if it has none to draw."""
    kind = int(model.geom_type[g])
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        m = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
        f0, nf = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
        vertices = np.asarray(model.mesh_vert[v0 : v0 + nv], dtype=np.float32)
        return vertices, np.asarray(model.mesh_face[f0 : f0 + nf], dtype=np.uint32)
    made = _primitive(kind, np.asarray(model.geom_size[g], dtype=np.float64))
    if made is None:
        return None
    return made.vertices.astype(np.float32), made.faces.astype(np.uint32)


@dataclass(frozen=True)
class TouchPoint:
    body: int
    position: NDArray[np.float64]  # in its body's frame (m)
    channel: tuple[int, int]  # (row, column) of the read-out frame


def touch_points(model: mujoco.MjModel) -> list[TouchPoint]:
    """The model's touch sites (a joint's point has one on each of its bodies)."""
    out = []
    for i in range(model.nsensor):
        match = TOUCH_NAME.match(model.sensor(i).name)
        if not match or model.sensor_type[i] != mujoco.mjtSensor.mjSENS_TOUCH:
            continue
        site = int(model.sensor_objid[i])
        out.append(TouchPoint(int(model.site_bodyid[site]), model.site_pos[site].copy(),
                              (int(match.group(1)), int(match.group(2)))))  # fmt: skip
    return out


class SimView:
    """A model's bodies and sensing points in the scene under ``root``."""

    def __init__(self, scene: viser.SceneApi, model: mujoco.MjModel, root: str = "/sim",
                 hand_bodies: frozenset[int] = frozenset(),
                 batch: Callable[[], contextlib.AbstractContextManager[None]] = (
                     contextlib.nullcontext)) -> None:  # fmt: skip
        """``batch``: viser's ``atomic`` of the connection ``scene`` speaks through (the tab's
        client, or the server), so a frame's moves reach the browser together."""
        self.scene, self.model, self.root, self.batch = scene, model, root, batch
        self.data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, self.data)
        self.frames: dict[int, Any] = {}  # body → its frame node
        self.clouds: dict[int, tuple[Any, list[tuple[int, int]]]] = {}  # body → dots, channels
        self.handles: list[Any] = [scene.add_frame(root, show_axes=False)]
        points = touch_points(model)
        touched = {p.body for p in points}
        for b in range(1, model.nbody):
            geoms = [
                g
                for g in range(
                    int(model.body_geomadr[b]),
                    int(model.body_geomadr[b]) + int(model.body_geomnum[b]),
                )
            ]
            if b in touched or any(model.geom_group[g] in DRAWN_GROUPS for g in geoms):
                self.frames[b] = scene.add_frame(f"{root}/body{b}", show_axes=False,
                                                 position=self.data.xpos[b],
                                                 wxyz=self.data.xquat[b])  # fmt: skip
        self.handles.extend(self.frames.values())
        for g in range(model.ngeom):
            if model.geom_group[g] not in DRAWN_GROUPS or model.geom_rgba[g][3] == 0:
                continue
            made = geom_mesh(model, g)
            if made is None:
                continue
            b = int(model.geom_bodyid[g])
            parent = f"{root}/body{b}" if b in self.frames else root
            rgba = model.geom_rgba[g]
            hand = b in hand_bodies
            self.handles.append(scene.add_mesh_simple(
                f"{parent}/geom{g}", made[0], made[1],
                color=HAND_COLOUR if hand else (np.asarray(rgba[:3]) * 255).astype(np.uint8),
                opacity=HAND_OPACITY if hand else (float(rgba[3]) if rgba[3] < 1 else None),
                position=model.geom_pos[g], wxyz=model.geom_quat[g],
            ))  # fmt: skip
        for b in sorted(touched):
            mine = [p for p in points if p.body == b]
            cloud = scene.add_point_cloud(
                f"{root}/body{b}/sensing", np.array([p.position for p in mine], dtype=np.float32),
                pressure_colours(np.zeros(len(mine)), 1.0), point_size=POINT_SIZE,
                point_shape="circle", precision="float32", point_shading="flat",
            )  # fmt: skip
            self.clouds[b] = (cloud, [p.channel for p in mine])
            self.handles.append(cloud)

    def colours(self, pressure: NDArray[np.float64] | None, threshold: float) -> dict[int, Any]:
        """Each body's sensing points' colours for ``pressure`` (rows × columns, raw units above
        the baseline)."""
        out = {}
        for b, (_, channels) in self.clouds.items():
            values = (
                np.zeros(len(channels)) if pressure is None
                else np.array([pressure[r, c] for r, c in channels])
            )  # fmt: skip
            out[b] = pressure_colours(values, threshold)
        return out

    def show(self, qpos: NDArray[np.float64], mocap: NDArray[np.float64],
             pressure: NDArray[np.float64] | None, threshold: float) -> None:  # fmt: skip
        """Pose every body for the joint positions ``qpos`` and the mocap bodies' poses
        (``mocap``: one x, y, z, qw, qx, qy, qz row each), and colour the sensing points."""
        data = self.data
        data.qpos[:] = qpos
        if len(mocap):
            data.mocap_pos[:] = mocap[:, :3]
            data.mocap_quat[:] = mocap[:, 3:]
        mujoco.mj_kinematics(self.model, data)
        colours = self.colours(pressure, threshold)
        with self.batch():
            for b, handle in self.frames.items():
                handle.position = data.xpos[b].copy()
                handle.wxyz = data.xquat[b].copy()
            for b, (cloud, _) in self.clouds.items():
                cloud.colors = colours[b]

    def shown_colours(self) -> NDArray[np.uint8]:
        """The sensing points' colours as last sent, body after body."""
        if not self.clouds:
            return np.zeros((0, 3), dtype=np.uint8)
        return np.concatenate([np.asarray(c.colors) for c, _ in self.clouds.values()])

    def sensing_points(self) -> NDArray[np.float64]:
        """Where the sensing points are now (m, the world's frame), in :meth:`shown_colours`'
        order."""
        out = []
        for b, (cloud, _) in self.clouds.items():
            turn = self.data.xmat[b].reshape(3, 3)
            out.append(np.asarray(cloud.points, dtype=np.float64) @ turn.T + self.data.xpos[b])
        return np.concatenate(out) if out else np.zeros((0, 3))

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The drawn bodies' origins' bounds now (m), the world's geoms left out."""
        origins = (
            np.array([self.data.xpos[b] for b in self.frames]) if self.frames else np.zeros((1, 3))
        )
        return origins.min(axis=0), origins.max(axis=0)

    def remove(self) -> None:
        for handle in reversed(self.handles):
            with contextlib.suppress(Exception):  # a node whose parent went first
                handle.remove()
        self.handles, self.frames, self.clouds = [], {}, {}


def iter_hand_bodies(model: mujoco.MjModel) -> Iterator[int]:
    """The bodies under the mount: the hand's, not the scene's."""
    mount = int(model.body("mount").id)
    for b in range(1, model.nbody):
        top = b
        while top > 0 and top != mount:
            top = int(model.body_parentid[top])
        if top == mount:
            yield b
