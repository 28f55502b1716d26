"""A simulation model as plain data: bodies, hinges, cables, motors and touch sites, in SI units
and the hand's frame at rest, built from what a build computes (never a second description).

One body per printed part, placed at the pin it turns on (the palm at the origin); one hinge per
pin, on its axis, limited to the joint's free range. A locked joint has no pin and no joint: its
parts are one printed part, so one body. Mass and inertia come from the part's mesh and the
print material's density; the BOM's mass is the same volume times the same density.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import PartsResult
from handloom.sim.hardware import ONYX

MM = 1e-3  # metres per millimetre
Vector = NDArray[np.float64]


class SimModelError(HandloomError):
    """A design cannot become a simulation model: the message names the part or joint."""


@dataclass(frozen=True)
class SimBody:
    """A printed part as a rigid body. ``origin`` is its frame's origin (hand frame, m); its
    mesh, hulls and centre of mass are in that frame (axes parallel to the hand's)."""

    name: str
    parent: str | None  # None: the palm, fixed to the wrist mount
    origin: Vector
    mesh: trimesh.Trimesh  # the deformed part, in m
    hulls: tuple[Vector, ...]  # convex pieces' vertices, in m (collision)
    mass: float  # kg
    com: Vector
    inertia: NDArray[np.float64]  # 3 × 3 about the centre of mass, kg·m²
    nodes: tuple[str, ...]


@dataclass(frozen=True)
class SimJoint:
    name: str  # the joint's node (k3, j7)
    parent: str
    child: str
    origin: Vector  # on the pin's axis, hand frame, m
    axis: Vector  # unit
    range: tuple[float, float]  # rad: the free range (where its parts hit nothing)
    driven: bool


@dataclass(frozen=True)
class SimSite:
    name: str
    body: str
    position: Vector  # hand frame at rest, m


@dataclass(frozen=True)
class SimWrap:
    """A cylinder on a pin's axis that a cable wraps: its radius is the cable's moment arm
    there (the lane's distance from the axis), ``side`` a site on the cable's side of it."""

    name: str
    body: str
    origin: Vector
    axis: Vector
    radius: float
    side: SimSite


@dataclass(frozen=True)
class SimTendon:
    """One side of a joint's closed loop, from the motor's spool along its routed path.
    ``path`` is sites and wraps in order; ``stiffness`` is EA over the cable's length."""

    name: str
    joint: str
    side: str  # flexor/extensor, or positive/negative for an adduction knuckle
    path: tuple[SimSite | SimWrap, ...]
    stiffness: float  # N/m
    damping: float  # N·s/m
    pretension: float  # N at rest


@dataclass(frozen=True)
class SimMotor:
    """A servo's spool: a carriage that slides along the cable by the spool's arc. Winding in
    moves it away from the wrist, so the pulling cable's path from the spool gets longer (the
    cable, of fixed length, stretches and pulls) while the other's, turned round a pulley on the
    far side, gets shorter and lets go: a closed loop."""

    name: str
    joint: str
    pull: str  # the tendon that shortens for a positive motor angle
    release: str
    spool: Vector  # the carriage's rest position, hand frame, m
    direction: Vector  # unit, out of the wrist: the way a positive motor angle moves it
    radius: float  # spool radius, m
    moment_arm: float  # m: the pulling cable's wrap radius at its joint
    torque_limit: float  # N·m
    speed_limit: float  # rad/s
    kp: float  # N·m/rad: a positive motor angle turns its joint positive


@dataclass(frozen=True)
class SimTouch:
    """A sensing point's touch site: a box on the hand, its z along the surface normal and its x
    along ``along`` (any direction square to the normal if None)."""

    name: str
    body: str
    position: Vector
    normal: Vector
    half_size: tuple[float, float, float]  # m
    row_channel: int
    column_channel: int
    cover: str
    along: Vector | None = None


@dataclass(frozen=True)
class SimModel:
    title: str
    bodies: tuple[SimBody, ...]
    joints: tuple[SimJoint, ...]
    tendons: tuple[SimTendon, ...] = ()
    motors: tuple[SimMotor, ...] = ()
    touches: tuple[SimTouch, ...] = ()
    readout: tuple[int, int] = (32, 32)  # rows × columns of the read-out board
    fixed_joints: tuple[str, ...] = ()  # joints whose free range is a single angle
    exclude: tuple[tuple[str, str], ...] = field(default=())  # body pairs touching at rest

    @property
    def mass(self) -> float:
        return sum(b.mass for b in self.bodies)

    def body(self, name: str) -> SimBody:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)


def _mass_properties(
    name: str, mesh_m: trimesh.Trimesh, volume_m3: float
) -> tuple[float, Vector, NDArray[np.float64]]:
    """Mass from the part's volume (the BOM's), centre and inertia from its closed mesh."""
    if volume_m3 <= 0 or not mesh_m.is_volume:
        raise SimModelError(
            f"part {name}: its mesh is not a closed volume, so it has no mass or inertia"
        )
    mass = volume_m3 * ONYX.density
    properties = mesh_m.mass_properties  # unit density
    inertia = np.asarray(properties.inertia, dtype=np.float64) / properties.mass * mass
    return mass, np.asarray(properties.center_mass, dtype=np.float64), inertia


def rigid_bodies(
    assembly: Assembly, parts: PartsResult, hulls: dict[str, tuple[Vector, ...]]
) -> tuple[SimBody, ...]:
    """One body per printed part, each at its parent joint's pin (the palm at the origin);
    ``hulls`` are each part's convex pieces in the hand's frame, in m."""
    into = {j.child: j for j in assembly.joints}
    out = []
    for part in parts.parts:
        joint = into.get(part.name)
        origin = np.zeros(3) if joint is None else np.asarray(joint.origin, dtype=np.float64) * MM
        mesh = part.mesh()
        mesh.apply_scale(MM)
        mesh.apply_translation(-origin)
        mass, com, inertia = _mass_properties(part.name, mesh, part.solid.volume() * MM**3)
        out.append(
            SimBody(
                name=part.name,
                parent=None if joint is None else joint.parent,
                origin=origin,
                mesh=mesh,
                hulls=tuple(h - origin for h in hulls[part.name]),
                mass=mass,
                com=com,
                inertia=inertia,
                nodes=part.nodes,
            )
        )
    return tuple(out)


def hinges(
    assembly: Assembly, free_ranges: dict[str, tuple[float, float]]
) -> tuple[tuple[SimJoint, ...], tuple[str, ...]]:
    """A hinge at every pin, limited to its free range; those that cannot turn at all are
    returned apart (they become fixed: a hinge needs a range that is not one angle)."""
    out, fixed = [], []
    for j in assembly.joints:
        low, high = free_ranges.get(j.node, j.range)
        if high - low < 1e-6:
            fixed.append(j.node)
            continue
        axis = np.asarray(j.axis, dtype=np.float64)
        out.append(
            SimJoint(
                name=j.node,
                parent=j.parent,
                child=j.child,
                origin=np.asarray(j.origin, dtype=np.float64) * MM,
                axis=axis / np.linalg.norm(axis),
                range=(float(np.radians(low)), float(np.radians(high))),
                driven=j.driven,
            )
        )
    return tuple(out), tuple(fixed)


def summary(model: SimModel) -> str:
    """One line: what the model has, as the commands print it."""
    points = {(t.row_channel, t.column_channel) for t in model.touches}
    return (
        f"{len(model.bodies)} bodies, {len(model.joints)} hinges, {len(model.motors)} motors, "
        f"{len(model.tendons)} cables, {len(points)} sensing points "
        f"({len(model.touches)} touch sites), "
        f"{model.mass * 1000:.1f} g"
    )
