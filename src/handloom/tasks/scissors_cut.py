"""The cut, modelled on the scissors' hinge: a sheet between the blades resists their closing.

A blade does not tear a MuJoCo body, so the sheets do not collide; each physics step this watch
finds where the upper blade crosses each sheet's plane (in the lower blade's frame, so a hand
that holds the scissors askew cuts askew) and applies the sheet's resistance as a torque on the
hinge, between the two halves:

- **paper** resists with :data:`PAPER_CUT_FORCE` at the point where the blades cross, while
  that point runs from the sheet's edge to the blade's tip; past the tip the sheet is cut
  through;
- **acrylic** does not cut: where the upper blade meets its face it is stopped by a stiff
  contact (:data:`ACRYLIC_STIFFNESS`), so the blades stay open on it however hard the thumb
  pushes.

Numbers: a single sheet of 80 g/m² paper takes 1-3 N at the blades' crossing point (measured
with office scissors; no published value fits a pair exactly), 2 N here; 2 mm acrylic needs
tens of newtons and a shear, far more than a knitted-sensor thumb can give, so it is a stop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from handloom.tasks.scissors_model import BLADE_LENGTH, OPEN_ANGLE, Sheet

PAPER_CUT_FORCE = 2.0  # N at the blades' crossing point
ACRYLIC_STIFFNESS = 2.0e5  # N/m at the blade's edge
ACRYLIC_DAMPING = 200.0  # N s/m
SQUARE = 0.9  # the blades must lie within ~25° of the sheets' plane to cut at all


@dataclass
class SheetState:
    sheet: Sheet
    engaged: bool = False  # the sheet has been between the blades
    reach: float = 0.0  # paper: how far along the blade the cut has run (m)
    through: bool = False  # paper: cut along the whole blade
    pressed: float = 0.0  # acrylic: the deepest the blade went into its face (m)
    peak_force: float = 0.0  # the largest force the sheet put on the blade (N)


@dataclass
class CutWatch:
    """Called every physics step (the scene's ``monitor``); keeps what the judge needs."""

    paper: SheetState
    acrylic: SheetState
    lowest_angle: float = OPEN_ANGLE
    _ids: tuple[int, int, int] | None = field(default=None, repr=False)

    def __call__(self, data: mujoco.MjData) -> None:
        if self._ids is None:
            model = data.model
            joint = model.joint("scissors_hinge")
            self._ids = (int(model.body("scissors").id), int(joint.qposadr[0]),
                         int(joint.dofadr[0]))  # fmt: skip
        body, qadr, dadr = self._ids
        angle = OPEN_ANGLE + float(data.qpos[qadr])  # between the blades
        self.lowest_angle = min(self.lowest_angle, angle)
        pivot = data.xpos[body]
        turn = data.xmat[body].reshape(3, 3)
        along, across = -turn[:, 0], -turn[:, 1]  # the lower blade, and toward the upper one
        torque = 0.0
        for state in (self.paper, self.acrylic):
            torque += self._resist(state, pivot, along, across, angle, float(data.qvel[dadr]))
        data.qfrc_applied[dadr] = torque

    def _resist(self, state: SheetState, pivot: np.ndarray, along: np.ndarray,
                across: np.ndarray, angle: float, speed: float) -> float:  # fmt: skip
        sheet = state.sheet
        if -along[0] < SQUARE or -across[1] < SQUARE or not sheet.z[0] < pivot[2] < sheet.z[1]:
            return 0.0  # blades forward (-x), the upper one toward -y, level with the sheet
        below = (sheet.face_y - pivot[1]) / across[1]  # the sheet's face off the lower blade
        edge = (sheet.edge_x - pivot[0]) * along[0] + (sheet.face_y - pivot[1]) * along[1]
        if below < 0 or edge > BLADE_LENGTH:
            return 0.0  # beside the blades, or short of their tips
        if not state.engaged:
            if below > BLADE_LENGTH * np.sin(angle):
                return 0.0  # not in the open blades' mouth
            state.engaged = True
        edge = max(edge, 0.0)
        # The upper blade's line across the sheet's plane: a point at distance a along the blade
        # is at height a * rise above the lower blade's line.
        rise = np.tan(max(angle, 0.0)) + along[1] / across[1]
        if sheet.name == "paper":
            if rise * BLADE_LENGTH <= below:  # the blades cross beyond their tips
                state.through, state.reach = True, BLADE_LENGTH
                return 0.0
            crossing = below / rise
            if crossing < edge:
                return 0.0  # the blades meet before the sheet's edge
            state.reach = max(state.reach, crossing)
            state.peak_force = max(state.peak_force, PAPER_CUT_FORCE)
            return float(PAPER_CUT_FORCE * crossing)
        # Acrylic: the blade's lowest point over the sheet is at its edge; it must stay above
        # the sheet's upper face.
        depth = (below + sheet.thickness) - max(edge, 0.005) * rise
        if depth <= 0:
            return 0.0
        state.pressed = max(state.pressed, depth)
        lever = max(edge, 0.005)
        force = ACRYLIC_STIFFNESS * depth - ACRYLIC_DAMPING * min(speed, 0.0) * lever
        state.peak_force = max(state.peak_force, force)
        return float(force * lever)
