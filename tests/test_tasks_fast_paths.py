"""The trial loop's numpy paths (made so the controller adds little to the simulation's step
time) give the numbers the plain formulas give: the board's noise drawn frames ahead is numpy's
two draws a frame, the mount's path through a frame is the step-by-step interpolation, and the
wrist's turn between waypoints is scipy's slerp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from handloom.sim.readout import DRAW_AHEAD, FULL_SCALE, GAIN, NoiseModel, Readout, ResponseModel
from handloom.tasks.sim_hand import mount_path


def _plain_frames(channels, rows, columns, noise, forces, times):
    """The read-out's model written out plainly: two draws of numpy's normal a frame."""
    rng = np.random.default_rng(noise.seed)
    offset = rng.uniform(0, noise.offset, (rows, columns))
    gain = np.exp(rng.normal(0, noise.layer_shift, (rows, columns)))
    drift = np.zeros((rows, columns))
    last = None
    out = []
    for force, now in zip(forces, times, strict=True):
        pressed = np.zeros((rows, columns))
        for (r, c), f in zip(channels, force, strict=True):
            pressed[r, c] += GAIN * f
        elapsed = 0.0 if last is None else now - last
        last = now
        drift += rng.normal(0, noise.drift * np.sqrt(elapsed), drift.shape)
        value = offset + drift + gain * pressed + rng.normal(0, noise.noise, drift.shape)
        out.append(np.clip(np.rint(value), 0, FULL_SCALE).astype(np.uint16))
    return out


def test_frames_drawn_ahead_are_the_plain_models_frames_exactly():
    channels = ((0, 0), (1, 2), (1, 2), (3, 1))  # two sites on one crossing add up
    noise = NoiseModel(seed=7)
    rng = np.random.default_rng(0)
    count = 2 * DRAW_AHEAD + 3  # past two refills of the drawn-ahead noise
    forces = rng.uniform(0, 120, (count, len(channels)))
    times = np.cumsum(rng.uniform(0.05, 0.15, count))
    readout = Readout(channels, 4, 3, noise, ResponseModel(enabled=False))  # the noise alone
    ours = [readout.frame(f, t) for f, t in zip(forces, times, strict=True)]
    plain = _plain_frames(channels, 4, 3, noise, forces, times)
    assert all(np.array_equal(a, b) for a, b in zip(ours, plain, strict=True))
    assert max(int(f.max()) for f in ours) == FULL_SCALE  # some reads saturate, as they do


@pytest.mark.parametrize("flip", [False, True])
def test_the_mounts_path_is_the_steady_step_by_step_interpolation(flip):
    start_turn = Rotation.from_euler("xyz", [10, -20, 30], degrees=True).as_quat()[[3, 0, 1, 2]]
    goal_turn = Rotation.from_euler("xyz", [14, -18, 41], degrees=True).as_quat()[[3, 0, 1, 2]]
    if flip:
        goal_turn = -goal_turn  # the same turn: the path must not go the long way round
    start, goal, steps = np.array([0.1, 0.2, 0.3]), np.array([0.12, 0.18, 0.25]), 45
    positions, turns = mount_path(start, start_turn, goal, goal_turn, steps)
    assert positions.shape == (steps, 3) and turns.shape == (steps, 4)
    np.testing.assert_allclose(positions[-1], goal)
    np.testing.assert_allclose(np.linalg.norm(turns, axis=1), 1.0)
    near = -start_turn if flip else start_turn  # the start's sign nearer the goal's
    for k in (0, steps // 2, steps - 1):
        u = (k + 1) / steps
        turn = near + u * (goal_turn - near)
        np.testing.assert_allclose(turns[k], turn / np.linalg.norm(turn))
        np.testing.assert_allclose(positions[k], start + u * (goal - start))
    # Against scipy: steady and the short way, within a nlerp's small lag behind a slerp.
    ends = Rotation.from_quat([start_turn[[1, 2, 3, 0]], goal_turn[[1, 2, 3, 0]]])
    middle = Slerp([0, 1], ends)((steps // 2 + 1) / steps)
    ours = Rotation.from_quat(turns[steps // 2][[1, 2, 3, 0]])
    assert (ours * middle.inv()).magnitude() < 1e-3


def test_the_boards_noise_has_the_models_statistics_however_it_is_drawn():
    """The noise as the model states it, measured on frames with nothing pressed, over a 32 × 32
    board: each channel's offset uniform in [0, offset), the read's noise and the drift's random
    walk of their stated sizes (the test above checks the drawing-ahead, not the model). A
    noise twice the model's, or a drift that does not grow with time, fails here."""
    noise = NoiseModel(seed=11)
    readout = Readout((), 32, 32, noise)
    dt, count = 0.1, 100
    frames = np.array([readout.frame(np.zeros(0), k * dt) for k in range(count)], dtype=float)
    # The offset: the first frame is the offset plus one read's noise (no drift yet).
    first = frames[0].ravel()
    assert abs(first.mean() - noise.offset / 2) < 0.05 * noise.offset
    assert first.min() > -3 * noise.noise and first.max() < noise.offset + 3 * noise.noise
    # Frame to frame: two reads' noise and one drift step, sd sqrt(2 noise² + drift² dt).
    clear = frames.min(axis=0) > 0  # channels never clipped at 0, where the spread is whole
    assert clear.sum() > 300
    steps = np.diff(frames[:, clear], axis=0)
    expected = np.sqrt(2 * noise.noise**2 + noise.drift**2 * dt + 2 / 12)  # + two roundings
    assert steps.std() == pytest.approx(expected, rel=0.05)
    # The drift over the run: its spread grows as drift × √t (the reads' noise added).
    late = (frames[-1] - frames[0])[clear]
    spread = np.sqrt(noise.drift**2 * (count - 1) * dt + 2 * noise.noise**2)
    assert late.std() == pytest.approx(spread, rel=0.1)
