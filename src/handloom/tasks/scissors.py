"""The scissors task's scene: office scissors lying open on a stand are put on the hand, which
then cuts a sheet of paper and tries a sheet of acrylic (paper: Section V-D).

Each trial does both, as the paper's video shows: the paper must be cut through, and the acrylic
must stop the cut (the blades stay open on it) with the controller registering the cut as done
on its pressure threshold rather than pushing on. The scissors' geometry is in
:mod:`~handloom.tasks.scissors_model`, the cut in :mod:`~handloom.tasks.scissors_cut`.

The scene's frame is the paper hand's grasp point (the centroid of its thumb's sensing points)
as the hand stands in the scissors, fingers down, thumb level, palm and blades facing -x; the
machine's waypoints place that point. Random by seed, the ranges of the ``[scene]`` table in
tasks/data/scissors.toml: the pair (:class:`~handloom.tasks.scissors_model.Pair`: blade length,
the large hole's length, the fingers' and the thumb's play, where the pivot sits from the
handles, mass, the handles' and the pivot's friction), where it lies on the hand within its
play (``scissors_dx_m``, ``scissors_dy_m``), and where each sheet's edge (``paper_dx_m``,
``acrylic_dx_m``) and face (``paper_dy_m``, ``acrylic_dy_m``) are, ±5 mm each.

Why the ±5 mm of placement is the sheets' and not the pair's on its stand: the trial starts with
the pair put on the hand (in the paper, by a person), its closed handles round the fingers and
the thumb with under a millimetre of play, so the pair cannot lie 5 mm off the hand without its
handles running through the fingers. Where the hand stands (the stand with the pair on it) may
be 5 mm off from where the arm's waypoints expect the sheets, which is the same as each sheet
5 mm off: that the machine must cope with, in both directions of the sheet's plane's normal and
along the cut.

The hand hangs from the arm on a stiff weld (:mod:`~handloom.tasks.arm_weld`), so that it
carries the scissors instead of shoving them along with contacts that sink in step by step.

The judge reads the scene's watch, which runs every physics step: held (after the lift, the
scissors move at most :data:`SLIP` in the palm's frame), paper cut through, acrylic met by the
blade and not cut (it gives past
:data:`~handloom.tasks.scissors_cut.ACRYLIC_CUT_FORCE`), pushed on for at most
:data:`ACRYLIC_PUSH_S` (the threshold must stop the thumb, not the sheet), and the trial ended
by the controller's threshold. The verdict says how hard and how long the thumb pushed on it.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from handloom.tasks.arm_weld import hang_on_weld, start_on_arm
from handloom.tasks.scene import HandInfo, Ranges, Scene, TrialRecord, Verdict, draw, scene_ranges
from handloom.tasks.scissors_cut import ACRYLIC_CUT_FORCE, CutWatch, SheetState
from handloom.tasks.scissors_model import (
    ACRYLIC_THICKNESS,
    PAPER_THICKNESS,
    SHEET_HEIGHT,
    Pair,
    Sheet,
    add_scissors,
    add_sheet,
    add_stand,
)

# Where the pivot lies from the grasp point of the paper hand standing on the scissors: under
# the thumb's first joint (its axis is the scissors' pivot axis), 10 cm below the thumb.
PIVOT = np.array([0.0102, 0.0458, -0.100])
# The sheets' stations: their edges 40 cm ahead of the stand (-x), the acrylic 20 cm aside.
PAPER_EDGE = -0.40
ACRYLIC_SIDE = -0.20
CUT_HEIGHT = 0.08  # the grasp point's height while cutting
SHEET_GAP = 0.002  # the sheet's lower face above the lower blade's line, as aimed
SLIP = 0.008  # m
LIFT = 0.04  # m: the scissors must leave the stand by this much
# s: the longest the blade may push on the acrylic. The threshold stops the thumb within a few
# frames of the blade meeting the sheet (0.1-0.4 s in the paper hand's trials on the first pair,
# 0.4-0.9 s on the drawn pairs at the slower close, seeds 1000-1019); a hand that
# pushes on until its motor's range ends or the state's 5 s run out fails here.
ACRYLIC_PUSH_S = 1.5
# The pair's shape: each ``[scene]`` range's name, and the Pair field it draws.
PAIR_RANGES = {
    "blade_length_m": "blade_length",
    "ring_length_m": "ring_length",
    "finger_play_m": "finger_play",
    "thumb_play_m": "thumb_play",
    "pivot_dx_m": "pivot_dx",
    "pivot_dy_m": "pivot_dy",
    "handle_friction": "friction",
    "pivot_friction_nm": "pivot_friction",
}


class _Watch:
    """Called every physics step: puts the hand on the arm at the start, runs the cut, and keeps
    how far the scissors have moved on the hand (in the palm's frame) since they were lifted."""

    def __init__(self, cut: CutWatch, rest_z: float) -> None:
        self.cut = cut
        self.rest_z = rest_z
        self.lifted_at: float | None = None  # when the scissors first rose LIFT off the stand
        self.slip = 0.0  # the most they have moved on the hand since then (m)
        self._held: np.ndarray | None = None
        self._ids: tuple[int, int] | None = None

    def __call__(self, data: mujoco.MjData) -> None:
        if self._ids is None:
            start_on_arm(data)
            self._ids = (int(data.model.body("scissors").id), int(data.model.body("palm").id))
        self.cut(data)
        scissors, palm = self._ids
        held = data.xmat[palm].reshape(3, 3).T @ (data.xpos[scissors] - data.xpos[palm])
        if self._held is None:
            if data.xpos[scissors][2] <= self.rest_z + LIFT:
                return
            self._held, self.lifted_at = held, float(data.time)
        self.slip = max(self.slip, float(np.linalg.norm(held - self._held)))


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator,
          ranges: Ranges | None = None) -> Scene:  # fmt: skip
    """The scene for one trial, its random values drawn from ``ranges`` (the machine file's
    ``[scene]`` table; None: the shipped one)."""
    ranges = scene_ranges("scissors", ranges)
    mass = draw(rng, ranges, "scissors_mass_kg")
    dx, dy = draw(rng, ranges, "scissors_dx_m"), draw(rng, ranges, "scissors_dy_m")
    paper_dx, acrylic_dx = draw(rng, ranges, "paper_dx_m"), draw(rng, ranges, "acrylic_dx_m")
    paper_dy, acrylic_dy = draw(rng, ranges, "paper_dy_m"), draw(rng, ranges, "acrylic_dy_m")
    noise = draw(rng, ranges, "noise_scale")
    # Drawn after the values above, so that those stay what they were for a seed.
    shape = {name: draw(rng, ranges, name) for name in PAIR_RANGES}
    pair = Pair(mass=mass, **{field: shape[name] for name, field in PAIR_RANGES.items()})
    pivot = PIVOT + np.array([dx, dy, 0.0])
    hang_on_weld(spec)
    add_stand(spec, PIVOT)
    add_scissors(spec, pivot, pair)
    blade_z = PIVOT[2] + CUT_HEIGHT
    z = (blade_z - SHEET_HEIGHT / 2, blade_z + SHEET_HEIGHT / 2)
    paper = Sheet("paper", PAPER_EDGE + paper_dx, PIVOT[1] - SHEET_GAP + paper_dy, z,
                  PAPER_THICKNESS)  # fmt: skip
    acrylic = Sheet(
        "acrylic",
        PAPER_EDGE + acrylic_dx,
        PIVOT[1] + ACRYLIC_SIDE - SHEET_GAP + acrylic_dy,
        z,
        ACRYLIC_THICKNESS,
    )
    add_sheet(spec, paper, [0.97, 0.97, 0.95, 1])
    add_sheet(spec, acrylic, [0.7, 0.85, 0.95, 0.6])
    watch = _Watch(CutWatch(SheetState(paper), SheetState(acrylic), pair.blade_length),
                   float(pivot[2]))  # fmt: skip

    def judge(record: TrialRecord) -> Verdict:
        if watch.lifted_at is None:
            return Verdict(False, f"the scissors never left the stand (highest "
                                  f"{(record.object_pose[:, 2].max() - pivot[2]) * 1000:.0f} mm "
                                  f"up)")  # fmt: skip
        slip = watch.slip
        if slip > SLIP:
            return Verdict(False, f"the scissors moved {slip * 1000:.0f} mm on the hand")
        p, a = watch.cut.paper, watch.cut.acrylic
        if not p.engaged:
            return Verdict(False, "the paper never came between the blades")
        if not p.through:
            return Verdict(False, f"the paper was cut {p.reach * 1000:.0f} mm, not through")
        if not a.engaged:
            return Verdict(False, "the acrylic never came between the blades")
        if a.cut or a.pressed > ACRYLIC_THICKNESS / 2:
            return Verdict(False, f"the blades cut the acrylic: pushed {a.peak_force:.0f} N "
                                  f"(it gives at {ACRYLIC_CUT_FORCE:g} N)")  # fmt: skip
        if a.peak_force <= 0:
            return Verdict(False, "the blades never closed on the acrylic: the cut ended first")
        if a.pushed_s > ACRYLIC_PUSH_S:
            return Verdict(False, f"the thumb pushed on the acrylic for {a.pushed_s:.1f} s (up "
                                  f"to {a.peak_force:.1f} N): the threshold did not stop it "
                                  f"within {ACRYLIC_PUSH_S:g} s")  # fmt: skip
        return Verdict(True, f"paper cut through; the acrylic stopped the blades at "
                             f"{a.peak_force:.1f} N, pushed {a.pushed_s:.2f} s; scissors held "
                             f"within {slip * 1000:.1f} mm")  # fmt: skip

    return Scene(
        origin=np.zeros(3),
        turn=Rotation.identity(),
        object_body="scissors",
        judge=judge,
        monitor=watch,
        values={"scissors_mass_kg": mass, "scissors_dx_m": dx, "scissors_dy_m": dy,
                "paper_dx_m": paper_dx, "paper_dy_m": paper_dy,
                "acrylic_dx_m": acrylic_dx, "acrylic_dy_m": acrylic_dy, "noise_scale": noise,
                **shape},
    )  # fmt: skip
