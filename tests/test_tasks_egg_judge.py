"""The egg's measure of success, on egg paths made by hand (the simulated hand never lifts the
egg yet, so its success path is checked here), and the wrist path's turn interpolation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from handloom.tasks import egg
from handloom.tasks.controller import _slerp
from handloom.tasks.scene import HandInfo, TrialRecord, scene_ranges


def _scene():
    spec = mujoco.MjSpec()
    # The scene hangs the hand's root (the body the runner moves) on a weld: a stand-in root.
    mount = spec.worldbody.add_body(name="mount", mocap=True, pos=[0, 0, 0.3])
    mount.add_geom(size=[0.01, 0, 0], mass=0.1, contype=0, conaffinity=0)
    scene = egg.build(spec, HandInfo("h", {"points": []}), np.random.default_rng(4))
    model = spec.compile()  # the scene MuJoCo accepts on its own
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return scene, model, data


def _record(lift: np.ndarray, slip: np.ndarray, end: np.ndarray, start: np.ndarray):
    """An egg path: at rest at ``start``, carried up by ``lift`` with the flange (plus ``slip``
    in the hand), put down at ``end``."""
    n = len(lift)
    flange = np.zeros((n, 7))
    flange[:, 3] = 1.0  # no turn
    flange[:, 2] = 0.2 + lift
    pose = np.zeros((n, 7))
    pose[:, 3] = 1.0
    pose[:, :3] = start + np.outer(lift, [0, 0, 1]) + slip
    pose[-1, :3] = end
    return TrialRecord(np.arange(n) * 0.1, ["s"] * n, pose, flange, np.zeros((n, 4)), "success", "")


def test_the_scene_is_an_egg_of_the_stated_size_and_mass_on_a_table():
    scene, model, data = _scene()
    g = model.geom("egg")
    assert g.size.tolist() == pytest.approx([egg.RADIUS, egg.RADIUS, egg.HALF_LENGTH])
    ranges = scene_ranges("egg")
    low, high = ranges["egg_mass_kg"]
    assert low <= model.body("egg").mass[0] <= high
    assert data.body("egg").xpos[2] == pytest.approx(egg.RADIUS)
    low, high = ranges["egg_dx_m"]
    assert low <= scene.values["egg_dx_m"] <= high


def test_a_lifted_shaken_and_returned_egg_succeeds_and_each_fault_is_named():
    scene, _, _ = _scene()
    start = np.array([scene.values["egg_dx_m"], scene.values["egg_dy_m"], egg.RADIUS])
    lift = np.concatenate([np.zeros(5), np.linspace(0, 0.08, 10), np.full(10, 0.08),
                           np.linspace(0.08, 0, 10)])  # fmt: skip
    still = np.zeros((len(lift), 3))
    assert scene.judge(_record(lift, still, start, start)).success
    slipping = still.copy()
    slipping[20:, 2] = -0.015  # slid 15 mm down in the hand while up
    assert "moved 15 mm in the hand" in scene.judge(_record(lift, slipping, start, start)).why
    assert "never lifted" in scene.judge(_record(lift * 0.2, still, start, start)).why
    dropped = start + np.array([0, 0, 0.03])
    assert "not back on the table" in scene.judge(_record(lift, still, dropped, start)).why
    away = start + np.array([0.05, 0, 0])
    assert "put back 50 mm from its place" in scene.judge(_record(lift, still, away, start)).why


def test_an_egg_that_turns_in_the_hand_while_lifted_fails():
    scene, _, _ = _scene()
    start = np.array([scene.values["egg_dx_m"], scene.values["egg_dy_m"], egg.RADIUS])
    lift = np.concatenate([np.zeros(5), np.linspace(0, 0.08, 10), np.full(10, 0.08),
                           np.linspace(0.08, 0, 10)])  # fmt: skip
    record = _record(lift, np.zeros((len(lift), 3)), start, start)
    rolled = Rotation.from_euler("x", np.where(np.arange(len(lift)) >= 20, 35.0, 0.0)[:, None],
                                 degrees=True).as_quat()  # fmt: skip
    record.object_pose[:, 3:] = rolled[:, [3, 0, 1, 2]]  # rolled 35° in the pinch, held up
    assert "the egg turned 35° in the hand" in scene.judge(record).why
    slight = Rotation.from_euler("x", np.where(np.arange(len(lift)) >= 20, 10.0, 0.0)[:, None],
                                 degrees=True).as_quat()  # fmt: skip
    record.object_pose[:, 3:] = slight[:, [3, 0, 1, 2]]
    assert scene.judge(record).success, scene.judge(record).why


def _pinched(per_contact: float) -> str:
    """The egg squeezed from both sides by two pads of two spheres each, every sphere pressing
    ``per_contact`` N (each contact under the one-contact limit); the judge's verdict."""
    spec = mujoco.MjSpec()
    mount = spec.worldbody.add_body(name="mount", mocap=True, pos=[0, 0, 0.3])
    mount.add_geom(size=[0.01, 0, 0], mass=0.1, contype=0, conaffinity=0)
    scene = egg.build(spec, HandInfo("h", {"points": []}), np.random.default_rng(4))
    dx, dy = scene.values["egg_dx_m"], scene.values["egg_dy_m"]
    for side in (1, -1):
        pad = spec.worldbody.add_body(
            name=f"pad{side:+d}", pos=[dx, dy + side * (egg.RADIUS + 0.004), egg.RADIUS]
        )
        pad.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
        for x in (-0.008, 0.008):
            pad.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.004], pos=[x, 0, 0],
                         mass=0.01)  # fmt: skip
    model = spec.compile()
    data = mujoco.MjData(model)
    assert scene.monitor is not None
    for side in (1, -1):
        data.xfrc_applied[model.body(f"pad{side:+d}").id, 1] = -side * 2 * per_contact
    for _ in range(600):
        mujoco.mj_step(model, data)
        scene.monitor(data)
    start = np.array([dx, dy, egg.RADIUS])
    return scene.judge(_record(np.full(3, 0.05), np.zeros((3, 3)), start, start)).why


def test_the_egg_is_crushed_by_the_whole_squeeze_though_no_one_contact_breaks_it():
    assert "the egg was crushed" in _pinched(0.75 * egg.CRUSHING_LOAD)  # 22.5 N a contact
    assert "crushed" not in _pinched(0.4 * egg.CRUSHING_LOAD)  # 12 N a contact: 24 N squeeze


@pytest.mark.parametrize("press", [0.5, 1.2])
def test_the_egg_breaks_above_the_limit_and_not_below(press):
    scene, model, data = _scene()
    assert scene.monitor is not None
    data.xfrc_applied[model.body("egg").id, 2] = -press * egg.BREAKING_FORCE  # pressed down
    for _ in range(400):
        mujoco.mj_step(model, data)
        scene.monitor(data)
    start = np.array([scene.values["egg_dx_m"], scene.values["egg_dy_m"], egg.RADIUS])
    verdict = scene.judge(_record(np.full(3, 0.05), np.zeros((3, 3)), start, start))
    assert ("the egg broke" in verdict.why) == (press > 1)


@pytest.mark.parametrize("u", [0.0, 0.3, 0.5, 0.99])
def test_the_wrist_turns_along_the_shorter_arc_as_scipy_does(u):
    a = Rotation.from_euler("xyz", [180, 0, 0], degrees=True)
    b = Rotation.from_euler("xyz", [150, 25, -40], degrees=True)
    ours = Rotation.from_quat(_slerp(a.as_quat(), b.as_quat(), u))  # x, y, z, w here
    theirs = Slerp([0, 1], Rotation.concatenate([a, b]))(u)
    assert (ours * theirs.inv()).magnitude() < 1e-9
