"""The scissors task's scene: office scissors lying open on a stand are put on the hand, which
then cuts a sheet of paper and tries a sheet of acrylic (paper: Section V-D).

Each trial does both, as the paper's video shows: the paper must be cut through, and the acrylic
must stop the cut (the blades stay open on it) with the controller registering the cut as done
on its pressure threshold rather than pushing on. The scissors' geometry is in
:mod:`~handloom.tasks.scissors_model`, the cut in :mod:`~handloom.tasks.scissors_cut`.

The scene's frame is the paper hand's grasp point (the centroid of its thumb's sensing points)
as the hand stands in the scissors, fingers down, thumb level, palm and blades facing -x; the
machine's waypoints place that point. Random by seed: where the scissors lie
(±:data:`PLACE_JITTER` in x and y) and their mass (:data:`~handloom.tasks.scissors_model.MASS`),
and where each sheet's edge (±:data:`EDGE_JITTER`) and face (±:data:`FACE_JITTER`) are.

The judge reads the scissors' path and the cut: held (after the lift, the scissors move at most
:data:`SLIP` against the flange), paper cut through, acrylic not cut and the trial ended by the
controller's threshold.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from handloom.tasks.scene import HandInfo, Scene, TrialRecord, Verdict
from handloom.tasks.scissors_cut import CutWatch, SheetState
from handloom.tasks.scissors_model import (
    ACRYLIC_THICKNESS,
    MASS,
    PAPER_THICKNESS,
    SHEET_HEIGHT,
    Sheet,
    add_scissors,
    add_sheet,
    add_stand,
)

# Where the pivot lies from the grasp point of the paper hand standing on the scissors: under
# the thumb's first joint (its axis is the scissors' pivot axis), 10 cm below the thumb.
PIVOT = np.array([0.0102, 0.0458, -0.100])
PLACE_JITTER = 0.001  # m, each way in x and y
# The sheets' stations: their edges 40 cm ahead of the stand (-x), the acrylic 20 cm aside.
PAPER_EDGE = -0.40
ACRYLIC_SIDE = -0.20
CUT_HEIGHT = 0.08  # the grasp point's height while cutting
SHEET_GAP = 0.002  # the sheet's lower face above the lower blade's line, as aimed
EDGE_JITTER = 0.005
FACE_JITTER = 0.0005
SLIP = 0.008  # m
LIFT = 0.04  # m: the scissors must leave the stand by this much


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator) -> Scene:
    mass = float(rng.uniform(*MASS))
    dx, dy = (float(v) for v in rng.uniform(-PLACE_JITTER, PLACE_JITTER, 2))
    paper_dx, acrylic_dx = (float(v) for v in rng.uniform(-EDGE_JITTER, EDGE_JITTER, 2))
    paper_dy, acrylic_dy = (float(v) for v in rng.uniform(-FACE_JITTER, FACE_JITTER, 2))
    pivot = PIVOT + np.array([dx, dy, 0.0])
    add_stand(spec, PIVOT)
    add_scissors(spec, pivot, mass)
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
    watch = CutWatch(SheetState(paper), SheetState(acrylic))
    rest = pivot.copy()

    def judge(record: TrialRecord) -> Verdict:
        z = record.object_pose[:, 2]
        up = z > rest[2] + LIFT
        if not up.any():
            return Verdict(False, f"the scissors never left the stand (highest "
                                  f"{(z.max() - rest[2]) * 1000:.0f} mm up)")  # fmt: skip
        first = int(np.argmax(up))
        flange = record.flange[first:]
        turn = Rotation.from_quat(flange[:, [4, 5, 6, 3]])
        held = turn.inv().apply(record.object_pose[first:, :3] - flange[:, :3])
        slip = float(np.linalg.norm(held - held[0], axis=1).max())
        if slip > SLIP:
            return Verdict(False, f"the scissors moved {slip * 1000:.0f} mm on the hand")
        p, a = watch.paper, watch.acrylic
        if not p.engaged:
            return Verdict(False, "the paper never came between the blades")
        if not p.through:
            return Verdict(False, f"the paper was cut {p.reach * 1000:.0f} mm, not through")
        if not a.engaged:
            return Verdict(False, "the acrylic never came between the blades")
        if a.pressed > ACRYLIC_THICKNESS / 2:
            return Verdict(False, "the blades went through the acrylic")
        return Verdict(True, f"paper cut through; the acrylic stopped the blades at "
                             f"{a.peak_force:.1f} N; scissors held within {slip * 1000:.1f} mm"
                       )  # fmt: skip

    return Scene(
        origin=np.zeros(3),
        turn=Rotation.identity(),
        object_body="scissors",
        judge=judge,
        monitor=watch,
        values={"scissors_mass_kg": mass, "scissors_dx_m": dx, "scissors_dy_m": dy,
                "paper_dx_m": paper_dx, "paper_dy_m": paper_dy,
                "acrylic_dx_m": acrylic_dx, "acrylic_dy_m": acrylic_dy},
    )  # fmt: skip
