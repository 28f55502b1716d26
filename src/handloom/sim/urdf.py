"""SimModel → URDF for the ROS side: the same links, revolute joints and limits as the MJCF.

URDF has no tendons, so the cables and spools are not in it; each driven joint's effort and
velocity limits are what its motor gives through its cable (the spool's radius against the
joint's moment arm). A joint that cannot turn is a fixed joint.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from handloom.sim.mjcf import hull_file, mesh_file, numbers
from handloom.sim.model import SimModel

MESHES = "meshes"


def urdf(model: SimModel) -> str:
    root = ET.Element("robot", name=model.title)
    for body in model.bodies:
        link = ET.SubElement(root, "link", name=body.name)
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=numbers(body.com), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=f"{body.mass:.9g}")
        i = body.inertia
        ET.SubElement(
            inertial,
            "inertia",
            ixx=f"{i[0, 0]:.9g}",
            iyy=f"{i[1, 1]:.9g}",
            izz=f"{i[2, 2]:.9g}",
            ixy=f"{i[0, 1]:.9g}",
            ixz=f"{i[0, 2]:.9g}",
            iyz=f"{i[1, 2]:.9g}",
        )
        visual = ET.SubElement(link, "visual")
        ET.SubElement(
            ET.SubElement(visual, "geometry"), "mesh", filename=f"{MESHES}/{mesh_file(body.name)}"
        )
        for k in range(len(body.hulls)):
            collision = ET.SubElement(link, "collision")
            ET.SubElement(
                ET.SubElement(collision, "geometry"),
                "mesh",
                filename=f"{MESHES}/{hull_file(body.name, k)}",
            )
    motors = {m.joint: m for m in model.motors}
    hinged = {j.child: j for j in model.joints}
    for body in model.bodies:
        if body.parent is None:
            continue
        parent = model.body(body.parent)
        joint = hinged.get(body.name)
        name = joint.name if joint is not None else f"fixed-{body.name}"
        element = ET.SubElement(
            root, "joint", name=name, type="revolute" if joint is not None else "fixed"
        )
        ET.SubElement(element, "parent", link=parent.name)
        ET.SubElement(element, "child", link=body.name)
        ET.SubElement(element, "origin", xyz=numbers(body.origin - parent.origin), rpy="0 0 0")
        if joint is None:
            continue
        ET.SubElement(element, "axis", xyz=numbers(joint.axis))
        motor = motors.get(joint.name)
        effort = velocity = 0.0
        if motor is not None:
            effort = motor.torque_limit / motor.radius * motor.moment_arm
            velocity = motor.speed_limit * motor.radius / motor.moment_arm
        ET.SubElement(
            element,
            "limit",
            lower=f"{joint.range[0]:.9g}",
            upper=f"{joint.range[1]:.9g}",
            effort=f"{effort:.6g}",
            velocity=f"{velocity:.6g}",
        )
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
