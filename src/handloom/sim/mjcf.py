"""SimModel → MJCF text for MuJoCo: SI units, radians, explicit inertias, meshes beside it.

The hand hangs from ``mount``, a mocap body a program moves (the arm's wrist); the palm is fixed
to it and every other part turns on its hinge. Each motor's spool is a carriage on a slider in
the mount, moved by a position servo whose control is the motor's angle (gear 1/r: the cable
moves r per radian), its force limited to the motor's torque.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from handloom.sim.cables import MOUNT
from handloom.sim.hardware import MOTOR, ONYX, TIMESTEP
from handloom.sim.model import SimBody, SimModel, SimSite, SimTouch, SimWrap, Vector

SPOOL_MASS = 1e-6  # kg: the carriage's own mass is negligible; the servo's inertia is armature
WRAP_HALF_LENGTH = 0.012  # m: wrap cylinders are infinite for wrapping; this is only drawn


def numbers(values: Sequence[float] | Vector, digits: int = 9) -> str:
    return " ".join(f"{float(v):.{digits}g}" for v in values)


def mesh_file(body: str) -> str:
    return f"{body}.stl"


def hull_file(body: str, k: int) -> str:
    return f"{body}-hull{k}.stl"


def z_to(normal: Vector) -> Vector:
    """The quaternion (w, x, y, z) turning +z onto ``normal``."""
    z = np.array([0.0, 0.0, 1.0])
    n = normal / np.linalg.norm(normal)
    c = float(z @ n)
    if c < -1 + 1e-9:
        return np.array([0.0, 1.0, 0.0, 0.0])
    axis = np.cross(z, n)
    q = np.array([1 + c, *axis])
    return np.asarray(q / np.linalg.norm(q), dtype=np.float64)


def _frame(normal: Vector, along: Vector | None) -> Vector:
    """The quaternion (w, x, y, z) turning +z onto ``normal`` and +x onto ``along``."""
    if along is None:
        return z_to(normal)
    z = normal / np.linalg.norm(normal)
    x = along - (along @ z) * z
    x = x / np.linalg.norm(x)
    matrix = np.column_stack([x, np.cross(z, x), z])
    x_, y_, z_, w = Rotation.from_matrix(matrix).as_quat()
    return np.array([w, x_, y_, z_])


def _inertial(parent: ET.Element, body: SimBody) -> None:
    i = body.inertia
    ET.SubElement(
        parent,
        "inertial",
        pos=numbers(body.com),
        mass=f"{body.mass:.9g}",
        fullinertia=numbers([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]),
    )


def _site(parent: ET.Element, site: SimSite, origin: Vector, cls: str) -> None:
    ET.SubElement(
        parent, "site", name=site.name, pos=numbers(site.position - origin), attrib={"class": cls}
    )


def _wrap(parent: ET.Element, wrap: SimWrap, origin: Vector) -> None:
    centre = wrap.origin - origin
    ET.SubElement(
        parent,
        "geom",
        name=wrap.name,
        type="cylinder",
        size=f"{wrap.radius:.9g}",
        fromto=numbers(
            [*(centre - wrap.axis * WRAP_HALF_LENGTH), *(centre + wrap.axis * WRAP_HALF_LENGTH)]
        ),
        attrib={"class": "wrap"},
    )
    _site(parent, wrap.side, origin, "cable")


def _touch(parent: ET.Element, touch: SimTouch, origin: Vector) -> None:
    ET.SubElement(
        parent,
        "site",
        name=touch.name,
        type="box",
        size=numbers(touch.half_size),
        pos=numbers(touch.position - origin),
        quat=numbers(_frame(touch.normal, touch.along)),
        attrib={"class": "touch"},
    )


def _defaults(root: ET.Element) -> None:
    default = ET.SubElement(root, "default")
    # Contacts as stiff as the step allows: MuJoCo's default (0.02 s) scales with the bodies'
    # mass, and parts of a few grams would sink millimetres into what they touch.
    ET.SubElement(
        default, "geom", friction=f"{ONYX.friction:g} 0.005 0.0001", solref=f"{4 * TIMESTEP:g} 1"
    )
    # Stiff joint limits: a cable pulls hundreds of newtons on parts of a few grams, and the
    # default soft limit (time constant 0.02 s) would let a joint sink far past its range.
    ET.SubElement(
        default, "joint", solreflimit=f"{4 * TIMESTEP:g} 1", solimplimit="0.95 0.99 0.001"
    )
    visual = ET.SubElement(default, "default", attrib={"class": "visual"})
    ET.SubElement(
        visual, "geom", type="mesh", contype="0", conaffinity="0", group="1", rgba="0.93 0.8 0.3 1"
    )
    collision = ET.SubElement(default, "default", attrib={"class": "collision"})
    ET.SubElement(collision, "geom", type="mesh", group="3", rgba="0.4 0.6 0.9 0.4")
    wrap = ET.SubElement(default, "default", attrib={"class": "wrap"})
    ET.SubElement(wrap, "geom", contype="0", conaffinity="0", group="4", rgba="0.5 0.5 0.5 0.3")
    cable = ET.SubElement(default, "default", attrib={"class": "cable"})
    ET.SubElement(cable, "site", size="0.0005", group="4", rgba="0.1 0.1 0.8 1")
    touch = ET.SubElement(default, "default", attrib={"class": "touch"})
    ET.SubElement(touch, "site", group="2", rgba="0.9 0.2 0.2 0.5")


def mjcf(model: SimModel, springs: dict[str, float] | None = None, meshdir: str = "meshes") -> str:
    """The MJCF of ``model``; ``springs`` gives each tendon's slack length (m), measured by
    MuJoCo at rest (:mod:`~handloom.sim.export` does that), else the rest polyline's."""
    root = ET.Element("mujoco", model=model.title)
    ET.SubElement(
        root,
        "compiler",
        angle="radian",
        meshdir=meshdir,
        inertiafromgeom="false",
        autolimits="true",
    )
    ET.SubElement(
        root, "option", timestep=f"{TIMESTEP:g}", integrator="implicitfast", gravity="0 0 -9.81"
    )
    custom = ET.SubElement(root, "custom")  # so a program reading the file knows the board
    ET.SubElement(custom, "numeric", name="readout", data=numbers(model.readout))
    _defaults(root)
    asset = ET.SubElement(root, "asset")
    for body in model.bodies:
        ET.SubElement(asset, "mesh", name=body.name, file=mesh_file(body.name))
        for k in range(len(body.hulls)):
            ET.SubElement(asset, "mesh", name=f"{body.name}-hull{k}", file=hull_file(body.name, k))
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 -0.3 0.6", dir="0 0.4 -1", directional="true")
    mount = ET.SubElement(world, "body", name=MOUNT, mocap="true")

    sites: dict[str, list[SimSite]] = {}
    wraps: dict[str, list[SimWrap]] = {}
    for tendon in model.tendons:
        for element in tendon.path:
            if isinstance(element, SimWrap):
                wraps.setdefault(element.body, []).append(element)
            elif element.body.startswith("spool-") or element.body == MOUNT:
                continue  # written with the spools
            else:
                sites.setdefault(element.body, []).append(element)
    touches: dict[str, list[SimTouch]] = {}
    for touch in model.touches:
        touches.setdefault(touch.body, []).append(touch)
    into = {j.child: j for j in model.joints}
    children: dict[str | None, list[SimBody]] = {}
    for body in model.bodies:
        children.setdefault(body.parent, []).append(body)

    def add(parent: ET.Element, body: SimBody, parent_origin: Vector) -> None:
        element = ET.SubElement(
            parent, "body", name=body.name, pos=numbers(body.origin - parent_origin)
        )
        _inertial(element, body)
        joint = into.get(body.name)
        if joint is not None:
            ET.SubElement(
                element,
                "joint",
                name=joint.name,
                type="hinge",
                axis=numbers(joint.axis),
                range=numbers(joint.range),
                damping="0.002",
            )
        ET.SubElement(
            element, "geom", name=f"{body.name}-visual", mesh=body.name, attrib={"class": "visual"}
        )
        for k in range(len(body.hulls)):
            ET.SubElement(
                element,
                "geom",
                name=f"{body.name}-hull{k}",
                mesh=f"{body.name}-hull{k}",
                attrib={"class": "collision"},
            )
        for site in sites.get(body.name, []):
            _site(element, site, body.origin, "cable")
        for wrap in wraps.get(body.name, []):
            _wrap(element, wrap, body.origin)
        for touch in touches.get(body.name, []):
            _touch(element, touch, body.origin)
        for child in children.get(body.name, []):
            add(element, child, body.origin)

    for body in children.get(None, []):
        add(mount, body, np.zeros(3))
    written: set[str] = set()
    for tendon in model.tendons:
        for element in tendon.path:
            if (
                isinstance(element, SimSite)
                and element.body == MOUNT
                and element.name not in written
            ):
                _site(mount, element, np.zeros(3), "cable")
                written.add(element.name)
    for motor in model.motors:
        spool = ET.SubElement(mount, "body", name=f"spool-{motor.joint}", pos=numbers(motor.spool))
        ET.SubElement(
            spool, "inertial", pos="0 0 0", mass=f"{SPOOL_MASS:g}", diaginertia="1e-12 1e-12 1e-12"
        )
        ET.SubElement(
            spool,
            "joint",
            name=f"{motor.name}-spool",
            type="slide",
            axis=numbers(motor.direction),
            # The horn's inertia, damping and gear friction, felt along the cable (÷ r², ÷ r)
            armature=f"{MOTOR.reflected_inertia / motor.radius**2:.6g}",
            damping=f"{MOTOR.back_emf_damping / motor.radius**2:.6g}",
            frictionloss=f"{MOTOR.gear_friction / motor.radius:.6g}",
        )
        ET.SubElement(spool, "site", name=f"{motor.joint}-spool", size="0.002", group="4")

    if model.exclude:
        contact = ET.SubElement(root, "contact")
        for a, b in model.exclude:
            ET.SubElement(contact, "exclude", body1=a, body2=b)
    if model.tendons:
        tendon_root = ET.SubElement(root, "tendon")
        for tendon in model.tendons:
            rest = (springs or {}).get(tendon.name)
            if rest is None:
                rest = sum(
                    float(np.linalg.norm(b.position - a.position))
                    for a, b in zip(
                        [p for p in tendon.path if isinstance(p, SimSite)],
                        [p for p in tendon.path if isinstance(p, SimSite)][1:],
                        strict=False,
                    )
                )
            slack = rest - tendon.pretension / tendon.stiffness
            spatial = ET.SubElement(
                tendon_root,
                "spatial",
                name=tendon.name,
                stiffness=f"{tendon.stiffness:.9g}",
                springlength=f"0 {slack:.9g}",
                damping=f"{tendon.damping:g}",
                width="0.0004",
                rgba="0.1 0.1 0.8 1",
            )
            for element in tendon.path:
                if isinstance(element, SimWrap):
                    ET.SubElement(spatial, "geom", geom=element.name, sidesite=element.side.name)
                else:
                    ET.SubElement(spatial, "site", site=element.name)
    if model.motors:
        actuator = ET.SubElement(root, "actuator")
        for motor in model.motors:
            ET.SubElement(
                actuator,
                "position",
                name=motor.name,
                joint=f"{motor.name}-spool",
                gear=f"{1 / motor.radius:.9g}",
                kp=f"{motor.kp:.9g}",
                forcerange=numbers([-motor.torque_limit, motor.torque_limit]),
                ctrlrange="-6.2832 6.2832",
            )
    sensor = ET.SubElement(root, "sensor")
    for joint in model.joints:
        ET.SubElement(sensor, "jointpos", name=f"angle-{joint.name}", joint=joint.name)
    for tendon in model.tendons:
        ET.SubElement(sensor, "tendonpos", name=f"length-{tendon.name}", tendon=tendon.name)
    for touch in model.touches:
        ET.SubElement(sensor, "touch", name=touch.name, site=touch.name)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
