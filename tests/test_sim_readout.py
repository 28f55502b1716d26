"""The read-out as slow and soft as the board: the frame's transfer time from the link, a board
that never gives a frame before it has arrived, the knit's saturating response with hysteresis
and creep, and the ghosts of a passive matrix exactly where the sneak paths put them."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.sim.readout import (
    BOARD_BAUD,
    FULL_SCALE,
    GAIN,
    LOGGED_FRAME_RATE_HZ,
    Board,
    NoiseModel,
    Readout,
    ReadoutError,
    ResponseModel,
    sneak,
    transfer_time,
)
from handloom.tasks.board_hand import BoardHand
from sim_hands import exported

QUIET = NoiseModel(enabled=False)


def _grid(rows: int = 4, columns: int = 4) -> tuple[tuple[int, int], ...]:
    """A sensing point at every crossing, one touch site each, row-major."""
    return tuple(itertools.product(range(rows), range(columns)))


def _forces(pressed: dict[tuple[int, int], float], rows: int = 4, columns: int = 4) -> np.ndarray:
    return np.array([pressed.get(c, 0.0) for c in _grid(rows, columns)])


def test_a_frame_takes_its_bytes_over_the_link_and_the_board_cannot_outrun_it():
    # 32 × 32 channels, 2 bytes each, 10 bits a byte on the wire (8N1), at 230400 baud
    assert transfer_time() == pytest.approx(32 * 32 * 2 * 10 / 230_400)
    assert 0.088 < transfer_time() < 0.090
    assert transfer_time(16, 32) == pytest.approx(transfer_time() / 2)
    assert transfer_time(baud=2 * BOARD_BAUD) == pytest.approx(transfer_time() / 2)
    readout = Readout(_grid(), 4, 4, QUIET)
    ceiling = 1 / transfer_time()  # 11.25 frames a second: the old loop's 11 Hz
    Board(readout, LOGGED_FRAME_RATE_HZ, transfer_time())  # the logged rate fits
    with pytest.raises(ReadoutError, match=r"at most 11\.25 frames a second"):
        Board(readout, ceiling * 1.05, transfer_time())
    with pytest.raises(ReadoutError, match="rate must be above 0"):
        Board(readout, 0.0, transfer_time())


def test_a_frame_is_never_newer_than_its_transfer_allows():
    readout = Readout(_grid(), 4, 4, QUIET, ResponseModel(enabled=False))
    delay = transfer_time()
    board = Board(readout, LOGGED_FRAME_RATE_HZ, delay)
    with pytest.raises(ReadoutError, match="no frame has arrived"):
        board.newest(0.0)
    scans = np.arange(10) / LOGGED_FRAME_RATE_HZ
    for k, t in enumerate(scans):
        board.scan(_forces({(0, 0): float(k)}), float(t))  # frame k reads 10·k at (0, 0)
    for now in np.linspace(delay, scans[-1] + delay, 57):
        frame = board.newest(float(now))
        newest = int(np.flatnonzero(scans + delay <= now + 1e-9)[-1])
        assert frame[0, 0] == GAIN * newest  # the newest fully arrived, no newer, no older
        assert board.newest_scanned_at == pytest.approx(scans[newest])
        assert now - board.newest_scanned_at >= delay - 1e-9


def test_in_a_trials_loop_each_tick_reads_the_frame_scanned_one_transfer_before():
    sim = SimHand.load(exported("wing_screw").xml, NoiseModel(seed=3))
    hand = BoardHand(sim, LOGGED_FRAME_RATE_HZ)
    step = float(sim.model.opt.timestep)
    period = 1 / LOGGED_FRAME_RATE_HZ
    ages = []
    for k in range(12):
        hand.advance_to_tick(k)
        hand.tactile_frame()
        scanned = hand.board.newest_scanned_at
        assert scanned == pytest.approx(k * period, abs=step)  # frame k, scanned on time
        ages.append(sim.time - scanned)
    assert min(ages) >= hand.board.delay_s - 1e-9  # never before it has fully arrived
    assert max(ages) <= hand.board.delay_s + step  # and read as soon as it has
    assert sim.time == pytest.approx(11 * period + hand.board.delay_s, abs=step)


def test_the_response_rises_steeply_then_flattens_and_never_passes_the_dividers_top():
    response = ResponseModel(ghosting=False)
    forces = np.array([0.0, 0.5, 1.0, 5, 10, 20, 40, 80, 160, 1e3, 1e5])
    reads = []
    for f in forces:  # each force on a fresh read-out: no hysteresis carried between them
        readout = Readout(((0, 0),), 1, 1, QUIET, response)
        reads.append(float(readout.frame(np.array([f]), 0.0)[0, 0]))
    reads = np.array(reads)
    assert reads[0] == 0 and np.all(np.diff(reads) >= 0)
    assert reads[1:3].tolist() == [round(GAIN * 0.5), round(GAIN * 1.0)]  # steep: GAIN at first
    assert reads[forces == 40][0] == pytest.approx(response.full / 2, abs=1)  # half at F0
    assert reads.max() <= response.full < FULL_SCALE  # saturates below the ADC's top
    assert reads[-1] >= response.full - 1
    slopes = np.diff(reads) / np.diff(forces)
    assert np.all(np.diff(slopes[1:8]) < 0)  # flattening all the way (the first two round alike)
    linear = Readout(((0, 0),), 1, 1, QUIET, ResponseModel(enabled=False))
    assert linear.frame(np.array([40.0]), 0.0)[0, 0] == 400  # the ideal sensor, for comparison


def test_unloading_reads_above_loading_and_a_held_load_creeps_up():
    readout = Readout(((0, 0),), 1, 1, QUIET, ResponseModel(ghosting=False))
    dt = 1 / LOGGED_FRAME_RATE_HZ
    up = np.linspace(0, 30, 15)
    times = iter(np.arange(100) * dt)
    loading = [float(readout.frame(np.array([f]), next(times))[0, 0]) for f in up]
    unloading = [float(readout.frame(np.array([f]), next(times))[0, 0]) for f in up[::-1]][::-1]
    gap = np.array(unloading) - np.array(loading)
    assert np.all(gap[:-1] >= 0) and gap[1:-1].max() >= 5  # the loop opens while it unloads
    soon = readout.frame(np.array([0.0]), 6.0)[0, 0]  # 3.8 s unloaded: the creep still holds
    rest = readout.frame(np.array([0.0]), 40.0)[0, 0]  # and it too recovers, in its own time
    assert soon > rest and rest <= 1
    held = Readout(((0, 0),), 1, 1, QUIET, ResponseModel(ghosting=False))
    first = float(held.frame(np.array([10.0]), 0.0)[0, 0])
    later = float(held.frame(np.array([10.0]), 20.0)[0, 0])
    # the junction's conductance grows by ~creep over a few creep times; the reading by less
    assert first < later <= first * (1 + ResponseModel().creep) + 1


def test_a_ghost_appears_where_the_sneak_path_predicts_and_nowhere_else():
    response = ResponseModel(recovery_s=1e-9, creep=0.0)
    press = {(0, 1): 20.0, (0, 3): 20.0, (2, 1): 20.0}  # (r1,c1), (r1,c2), (r2,c1)
    frame = Readout(_grid(), 4, 4, QUIET, response).frame(_forces(press), 0.0).astype(float)
    pressed = np.zeros((4, 4), bool)
    for r, c in press:
        pressed[r, c] = True
    ghosts = np.argwhere((frame > 0) & ~pressed)
    assert ghosts.tolist() == [[2, 3]]  # (r2, c2) and only there
    g = 20.0 / response.half_force  # each pressed junction's conductance over the reference
    series = 1 / (3 / g)  # the one sneak path: three equal junctions in series
    assert frame[2, 3] == round(response.full * series / (1 + series))
    # Without the third press there is no sneak path, and no ghost.
    two = {(0, 1): 20.0, (0, 3): 20.0}
    frame = Readout(_grid(), 4, 4, QUIET, response).frame(_forces(two), 0.0)
    assert frame[2, 3] == 0 and np.count_nonzero(frame) == 2
    # A matrix read with isolation (ghosting off) reads only the pressed points.
    isolated = Readout(_grid(), 4, 4, QUIET, ResponseModel(ghosting=False))
    assert np.count_nonzero(isolated.frame(_forces(press), 0.0)) == 3


def test_sneak_conductance_is_the_sum_over_three_junction_paths():
    rng = np.random.default_rng(5)
    g = np.where(rng.random((5, 6)) < 0.5, rng.uniform(0.1, 2.0, (5, 6)), 0.0)
    plain = np.zeros_like(g)
    for i, j, r, c in itertools.product(range(5), range(6), range(5), range(6)):
        if r != i and c != j and g[i, c] > 0 and g[r, c] > 0 and g[r, j] > 0:
            plain[i, j] += 1 / (1 / g[i, c] + 1 / g[r, c] + 1 / g[r, j])
    np.testing.assert_allclose(sneak(g), plain)
    assert plain.max() > 0  # the draw has sneak paths to find
    one_row = np.zeros((5, 6))
    one_row[2] = 1.0
    assert not sneak(one_row).any()  # one row: no path back through another
