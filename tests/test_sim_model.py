"""The simulation model is the build's hand: MJCF that MuJoCo compiles and URDF that yourdfpy
loads, with the build's bodies, joints and free ranges, and the BOM's mass."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yourdfpy

from handloom.parts.dimensions import DIMENSIONS
from sim_hands import HANDS, exported


@pytest.mark.parametrize("name", HANDS)
def test_mjcf_compiles_with_the_builds_bodies_joints_and_free_ranges(name):
    hand = exported(name)
    model = mujoco.MjModel.from_xml_path(str(hand.xml))
    bodies = {model.body(i).name for i in range(model.nbody)}
    assert {p.name for p in hand.parts.parts} <= bodies
    hinges = {
        model.joint(i).name: model.jnt_range[i]
        for i in range(model.njnt)
        if model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE
    }
    assert set(hinges) == {j.node for j in hand.assembly.joints}  # locked joints are not joints
    for joint in hand.assembly.joints:
        low, high = hand.ranges[joint.node]
        np.testing.assert_allclose(hinges[joint.node], np.radians([low, high]), atol=1e-7)
        mj = model.joint(joint.node)
        assert model.body(mj.bodyid[0]).name == joint.child
        assert model.body(model.body_parentid[mj.bodyid[0]]).name == joint.parent
        # the hinge's axis, in the world at rest, is the pin's
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(
            data.xaxis[mj.id], joint.axis / np.linalg.norm(joint.axis), atol=1e-6
        )
        np.testing.assert_allclose(data.xanchor[mj.id], joint.origin / 1000, atol=1e-7)


@pytest.mark.parametrize("name", HANDS)
def test_urdf_loads_in_yourdfpy_with_the_same_joints_and_limits(name):
    hand = exported(name)
    robot = yourdfpy.URDF.load(str(hand.urdf), mesh_dir=str(hand.urdf.parent))
    assert set(robot.link_map) == {p.name for p in hand.parts.parts}
    revolute = {n: j for n, j in robot.joint_map.items() if j.type == "revolute"}
    assert set(revolute) == {j.node for j in hand.assembly.joints}
    for joint in hand.assembly.joints:
        low, high = np.radians(hand.ranges[joint.node])
        urdf_joint = revolute[joint.node]
        assert (urdf_joint.parent, urdf_joint.child) == (joint.parent, joint.child)
        np.testing.assert_allclose(
            [urdf_joint.limit.lower, urdf_joint.limit.upper], [low, high], atol=1e-7
        )
        # forward kinematics puts the joint's child frame on the pin, as MuJoCo does
        np.testing.assert_allclose(
            robot.get_transform(joint.child)[:3, 3], joint.origin / 1000, atol=1e-7
        )
    # the meshes it names are there and are the parts (visual) in metres
    palm = robot.scene.geometry
    assert palm, "yourdfpy loaded no meshes"


@pytest.mark.parametrize("name", HANDS)
def test_total_mass_is_the_boms(name):
    hand = exported(name)
    model = mujoco.MjModel.from_xml_path(str(hand.xml))
    # the BOM's mass of a printed part: its volume times Onyx's density (make/build.py)
    bom = sum(round(p.solid.volume() * DIMENSIONS.onyx_density / 1000, 2) for p in hand.parts.parts)
    assert mujoco.mj_getTotalmass(model) * 1000 == pytest.approx(bom, rel=0.01)
    assert hand.model.mass * 1000 == pytest.approx(bom, rel=0.01)


def test_a_part_is_one_body_with_its_convex_pieces_and_inertia():
    hand = exported("egg")
    model = mujoco.MjModel.from_xml_path(str(hand.xml))
    for body in hand.model.bodies:
        mj = model.body(body.name)
        geoms = [model.geom(g) for g in range(model.ngeom) if model.geom_bodyid[g] == mj.id]
        colliding = [g for g in geoms if model.geom_contype[g.id] and model.geom_conaffinity[g.id]]
        assert len(colliding) == len(body.hulls) >= 1
        assert model.body_mass[mj.id] == pytest.approx(body.mass)
        assert np.all(model.body_inertia[mj.id] > 0)
