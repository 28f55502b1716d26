"""Touch sensors where the fibres cross: a probe pressed on a sensing point raises that point's
channel of the read-out frame and no other; with the noise off the reading grows with force."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.sim.model import SimTouch
from handloom.sim.readout import (
    FULL_SCALE,
    GAIN,
    NoiseModel,
    Readout,
    ResponseModel,
    frame_bytes,
    frame_from_bytes,
)
from handloom.sim.touch import PATCH_RADIUS
from sim_hands import HANDS, exported

PROBE_RADIUS = 0.001  # m: a blunt pin, smaller than the gap between sensing points
START = 0.004  # m: the probe starts this far off the surface, along the point's normal
PRESS = 8.0  # N: a firm press, where a raw unit of the reading is under 1% of the force


def _probed(name: str, touch_index: int) -> tuple[SimHand, int]:
    """The hand with a probe on a slider along the sensing point's normal; returns the hand and
    the probe's degree of freedom."""
    hand = exported(name)
    touch = hand.model.touches[touch_index]
    spec = mujoco.MjSpec.from_file(str(hand.xml))
    start = touch.position + touch.normal * (START + PROBE_RADIUS)
    probe = spec.worldbody.add_body(name="probe", pos=start.tolist())
    probe.add_joint(name="probe", type=mujoco.mjtJoint.mjJNT_SLIDE,
                    axis=(-touch.normal).tolist(), damping=2.0)  # fmt: skip
    probe.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PROBE_RADIUS, 0, 0])
    probe.mass = 0.05  # heavy enough that its contact is stiff (MuJoCo scales it by mass)
    probe.inertia = [1e-6, 1e-6, 1e-6]
    probe.explicitinertial = True
    model = spec.compile()
    model.opt.gravity[:] = 0  # the press is the only force on the probe
    return SimHand(model, NoiseModel(enabled=False)), int(model.joint("probe").dofadr[0])


def _probe_contact(hand: SimHand, axis: np.ndarray, press: float) -> tuple[float, float, float]:
    """The probe's contact normal force (N) and the range the press (N) allows it: with the
    facet's normal at θ to the slide, N·cos θ ± μ·N·sin θ = press (static friction either way)."""
    model, data = hand.model, hand.data
    probe = model.body("probe").id
    wrench = np.zeros(6)
    normal, low, high = 0.0, 0.0, 0.0
    for i in range(data.ncon):
        contact = data.contact[i]
        bodies = {int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2])}
        if probe not in bodies:
            continue
        mujoco.mj_contactForce(model, data, i, wrench)
        cos = abs(float(np.dot(contact.frame[:3], axis)))
        sin = float(np.sqrt(max(0.0, 1 - cos**2)))
        mu = float(contact.friction[0])
        normal += wrench[0]
        low = max(low, press / (cos + mu * sin))
        high = max(high, press / max(cos - mu * sin, 1e-9))
    assert normal > 0, "the probe touches nothing"
    return normal, low, high


def _press(hand: SimHand, dof: int, force: float) -> np.ndarray:
    hand.data.qfrc_applied[dof] = force
    hand.step(0.4)
    return hand.tactile_frame()


SENSED = [(h, i) for h in HANDS if exported(h).model.touches
          for i, t in enumerate(exported(h).model.touches) if "-on-" not in t.name]  # fmt: skip


@pytest.mark.parametrize(("name", "index"), SENSED)
def test_a_probe_on_a_sensing_point_raises_its_channel_and_no_other(name, index):
    touch = exported(name).model.touches[index]
    hand, dof = _probed(name, index)
    assert hand.tactile_frame().max() == 0  # noise off, nothing pressed
    frame = _press(hand, dof, PRESS)
    normal, low, high = _probe_contact(hand, touch.normal, PRESS)
    # the press, balanced along the slide by the contact's normal force and its friction: the
    # normal force is the press itself where the hull is square to the point's normal, more
    # where its facet leans, within the friction cone's two extremes
    assert low * (1 - 1e-3) <= normal <= high * (1 + 1e-3), (normal, low, high)
    # the channel reads that normal force through the knit's response (one pressed junction: no
    # sneak path), to the raw unit
    response = ResponseModel()
    g = normal / response.half_force
    expected = response.full * g / (1 + g)
    assert abs(int(frame[touch.row_channel, touch.column_channel]) - expected) <= 0.5 + 1e-6
    others = frame.copy()
    others[touch.row_channel, touch.column_channel] = 0
    assert others.max() == 0, np.argwhere(others)


@pytest.mark.parametrize("name", [h for h in HANDS if exported(h).model.touches])
def test_with_the_noise_off_the_reading_grows_with_the_force(name):
    touch = exported(name).model.touches[0]
    hand, dof = _probed(name, 0)
    readings = [int(_press(hand, dof, f)[touch.row_channel, touch.column_channel]) for f in
                (0.5, 1.0, 2.0, 4.0)]  # fmt: skip
    assert readings == sorted(readings) and len(set(readings)) == 4, readings


def test_the_frame_is_the_boards_layout_and_bytes():
    model = exported("egg").model
    hand = SimHand.load(exported("egg").xml, NoiseModel(enabled=False))
    frame = hand.tactile_frame()
    assert frame.shape == model.readout == (32, 32) and frame.dtype == np.uint16
    assert len(frame_bytes(frame)) == 2048  # what the authors' code reads a frame
    values = np.arange(1024, dtype=np.uint16).reshape(32, 32) % (FULL_SCALE + 1)
    assert np.array_equal(frame_from_bytes(frame_bytes(values)), values)
    channels = {(t.row_channel, t.column_channel) for t in model.touches}
    assert len(channels) == len(exported("egg").mapping["points"]) == 24  # a pair a point


def test_the_noise_model_offsets_drifts_and_can_be_turned_off():
    channels = ((0, 0), (1, 1))
    noisy = Readout(channels, 4, 4, NoiseModel(seed=1))
    quiet = Readout(channels, 4, 4, NoiseModel(enabled=False))
    pressed = np.array([1.0, 0.0])
    first = noisy.frame(pressed, 0.0).astype(float)
    later = noisy.frame(pressed, 100.0).astype(float)
    assert first[2:, 2:].max() > 0  # every channel has its offset, pressed or not
    assert not np.array_equal(first, later)  # drift and noise
    exact = quiet.frame(pressed, 0.0)
    assert exact[0, 0] == GAIN and exact.sum() == GAIN
    again = Readout(channels, 4, 4, NoiseModel(seed=1)).frame(pressed, 0.0)
    assert np.array_equal(again, first)  # a seed is a session: the same noise


def test_a_press_between_two_sensing_points_loads_the_nearer_crossing_only():
    """The knit spreads a press over a patch, so a site's footprint reaches half-way to the next
    point of its cover: a press 40 % of the way from one point to its neighbour (4 mm off the
    first on the egg's fingers, outside the old 5.5 mm squares) is felt there and only there."""
    hand = exported("egg")
    # points on one part only (no second site over a joint), the press's ray stays in their part
    doubled = {t.name.split("-on-")[0] for t in hand.model.touches if "-on-" in t.name}
    touches = [t for t in hand.model.touches if "-on-" not in t.name and t.name not in doubled]

    def nearest_mate(touch: SimTouch) -> SimTouch:
        mates = [t for t in touches if t.cover == touch.cover and t is not touch]
        return min(mates, key=lambda t: float(np.linalg.norm(t.position - touch.position)))

    first = touches[0]
    second = nearest_mate(first)
    # where the two points are once the hand has settled on its servos (its knuckles give a
    # little under the cables' pretension)
    settled = SimHand.load(hand.xml, NoiseModel(enabled=False))
    settled.step(0.4)
    a, b = (settled.data.site(t.name).xpos.copy() for t in (first, second))
    at = a + 0.4 * (b - a)
    assert np.linalg.norm(at - a) > 1.5 * 0.00183 * 1.2  # beyond the old 5.5 mm square
    spec = mujoco.MjSpec.from_file(str(hand.xml))
    probe = spec.worldbody.add_body(
        name="probe", pos=(at + first.normal * (START + PROBE_RADIUS)).tolist()
    )
    probe.add_joint(name="probe", type=mujoco.mjtJoint.mjJNT_SLIDE,
                    axis=(-first.normal).tolist(), damping=2.0)  # fmt: skip
    probe.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PROBE_RADIUS, 0, 0])
    probe.mass = 0.05
    probe.inertia = [1e-6, 1e-6, 1e-6]
    probe.explicitinertial = True
    model = spec.compile()
    model.opt.gravity[:] = 0
    sim = SimHand(model, NoiseModel(enabled=False))
    frame = _press(sim, int(model.joint("probe").dofadr[0]), 1.0)
    assert frame[first.row_channel, first.column_channel] >= GAIN * 0.9
    assert frame[second.row_channel, second.column_channel] == 0
    others = frame.copy()
    others[first.row_channel, first.column_channel] = 0
    assert others.max() == 0, np.argwhere(others)


def _support(touch: SimTouch, direction: np.ndarray) -> float:
    """How far the site's footprint (a rectangle on the surface) reaches along ``direction``."""
    assert touch.along is not None
    x = touch.along
    y = np.cross(touch.normal, x)
    return touch.half_size[0] * abs(direction @ x) + touch.half_size[1] * abs(direction @ y)


def _towards(touch: SimTouch, offset: np.ndarray) -> tuple[np.ndarray, float]:
    """The direction of ``offset`` in ``touch``'s own plane, and its length there."""
    along = offset - (offset @ touch.normal) * touch.normal
    length = float(np.linalg.norm(along))
    return along / length, length


@pytest.mark.parametrize("name", [h for h in HANDS if exported(h).model.touches])
def test_the_footprints_of_a_cover_meet_but_never_overlap(name):
    """Each footprint reaches half-way to its nearest neighbour: two sites of a cover are apart
    along the line between them (a separating axis), and each reaches its nearest neighbour's
    half-way mark unless the contact patch's radius stops it first. Each footprint lies in its
    own plane, so where the surface leans between two sites (the egg's flared, turned tips lean
    25 degrees) each is measured toward the other in its own plane, and the distance between
    them along the surface is the mean of the two."""
    touches = [t for t in exported(name).model.touches if "-on-" not in t.name]
    for a in touches:
        mates = [t for t in touches if t.cover == a.cover and t is not a]
        if not mates:
            continue
        gaps = []
        for b in mates:
            u, here = _towards(a, b.position - a.position)
            v, there = _towards(b, a.position - b.position)
            distance = (here + there) / 2
            assert _support(a, u) + _support(b, v) <= distance + 1e-4, (a.name, b.name)
            gaps.append(here)
        assert a.half_size[0] >= min(PATCH_RADIUS, min(gaps) / 2) - 1e-4, a.name
