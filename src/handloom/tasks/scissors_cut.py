"""The cut, modelled on the scissors' hinge: a sheet between the blades resists their closing.

A blade does not tear a MuJoCo body, so the sheets do not collide; each physics step this watch
finds where the upper blade crosses each sheet's plane (in the lower blade's frame, so a hand
that holds the scissors askew cuts askew) and applies the sheet's resistance as a torque on the
hinge, between the two halves:

- **paper** resists with :data:`PAPER_CUT_FORCE` at the point where the blades cross, while
  that point runs from the sheet's edge to the blade's tip; past the tip the sheet is cut
  through;
- **acrylic**: where the upper blade meets its face it is stopped by a stiff contact
  (:data:`ACRYLIC_STIFFNESS`), until the blade's force on it passes
  :data:`ACRYLIC_CUT_FORCE`: then the sheet gives (the blades bite through and close) and it
  is cut. A hand that pushes on past its cut threshold cuts it, so "not cut" can fail.

Numbers: a single sheet of 80 g/m² paper takes 1-3 N at the blades' crossing point (measured
with office scissors; no published value fits a pair exactly), 2 N here; 2 mm acrylic (PMMA,
shear strength about 60 MPa) needs its edge crushed and sheared: 60 N at the blade is taken as
the force at which an office pair's blades bite into it (assumed; no measurement of scissors on
acrylic is published). The paper hand's thumb, stopped by its threshold, puts 24-41 N on it
on the first pair (seeds 0-3), so the margin is half again; a thumb that pushes on does cut it.
On the drawn pairs it puts 13-47 N on it, and 61-82 N on 3 of seeds 1000-1019 (docs/tasks.md).
The acrylic's damping goes on the hinge's own damping (``dof_damping``, which MuJoCo's
implicit integrators take implicitly), not into the torque applied: applied explicitly it was
unstable once the sheet's edge lay far out along the blade (its damping about the hinge grows
with the square of that distance; at 60 mm it passed what the upper half's inertia bears at a
0.5 ms step, and the blade rang through the sheet at the first touch).
The watch also keeps how long the blade was pushed against the acrylic (over
:data:`PUSH_FELT`), so the judge can say the thumb pushed on too long.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from handloom.tasks.scissors_model import BLADE_LENGTH, OPEN_ANGLE, Sheet

PAPER_CUT_FORCE = 2.0  # N at the blades' crossing point
ACRYLIC_STIFFNESS = 2.0e5  # N/m at the blade's edge
ACRYLIC_DAMPING = 200.0  # N s/m
ACRYLIC_CUT_FORCE = 60.0  # N at the blade: past this the acrylic gives (assumed; docstring)
PUSH_FELT = 1.0  # N: a push on the acrylic at least this hard counts toward its duration
SQUARE = 0.9  # the blades must lie within ~25° of the sheets' plane to cut at all


@dataclass
class SheetState:
    sheet: Sheet
    engaged: bool = False  # the sheet has been between the blades
    reach: float = 0.0  # paper: how far along the blade the cut has run (m)
    through: bool = False  # paper: cut along the whole blade
    pressed: float = 0.0  # acrylic: the deepest the blade went into its face (m)
    peak_force: float = 0.0  # the largest force the sheet put on the blade (N)
    pushed_s: float = 0.0  # acrylic: how long the blade pushed on it at PUSH_FELT or more (s)
    cut: bool = False  # acrylic: it gave under more than ACRYLIC_CUT_FORCE


@dataclass
class CutWatch:
    """Called every physics step (the scene's ``monitor``); keeps what the judge needs."""

    paper: SheetState
    acrylic: SheetState
    blade_length: float = BLADE_LENGTH  # this trial's pair's (m)
    lowest_angle: float = OPEN_ANGLE
    _ids: tuple[int, int, int] | None = field(default=None, repr=False)
    _hinge_damping: float = field(default=0.0, repr=False)  # the hinge's own, without a sheet

    def __call__(self, data: mujoco.MjData) -> None:
        if self._ids is None:
            model = data.model
            joint = model.joint("scissors_hinge")
            self._ids = (int(model.body("scissors").id), int(joint.qposadr[0]),
                         int(joint.dofadr[0]))  # fmt: skip
            self._hinge_damping = float(model.dof_damping[self._ids[2]])
        body, qadr, dadr = self._ids
        angle = OPEN_ANGLE + float(data.qpos[qadr])  # between the blades
        self.lowest_angle = min(self.lowest_angle, angle)
        pivot = data.xpos[body]
        turn = data.xmat[body].reshape(3, 3)
        along, across = -turn[:, 0], -turn[:, 1]  # the lower blade, and toward the upper one
        torque, damping = 0.0, self._hinge_damping
        for state in (self.paper, self.acrylic):
            sheet_torque, sheet_damping = self._resist(
                state,
                pivot,
                along,
                across,
                angle,
                float(data.qvel[dadr]),
                float(data.model.opt.timestep),
                self.blade_length,
            )
            torque, damping = torque + sheet_torque, damping + sheet_damping
        data.qfrc_applied[dadr] = torque
        data.model.dof_damping[dadr] = damping

    def _resist(self, state: SheetState, pivot: np.ndarray, along: np.ndarray,
                across: np.ndarray, angle: float, speed: float, step: float,
                length: float) -> tuple[float, float]:  # fmt: skip
        """The sheet's torque on the hinge (N·m, opening) and its damping there (N·m s)."""
        sheet = state.sheet
        if -along[0] < SQUARE or -across[1] < SQUARE or not sheet.z[0] < pivot[2] < sheet.z[1]:
            return 0.0, 0.0  # blades forward (-x), the upper one toward -y, level with the sheet
        below = (sheet.face_y - pivot[1]) / across[1]  # the sheet's face off the lower blade
        edge = (sheet.edge_x - pivot[0]) * along[0] + (sheet.face_y - pivot[1]) * along[1]
        if below < 0 or edge > length:
            return 0.0, 0.0  # beside the blades, or short of their tips
        if not state.engaged:
            if below > length * np.sin(angle):
                return 0.0, 0.0  # not in the open blades' mouth
            state.engaged = True
        edge = max(edge, 0.0)
        # The upper blade's line across the sheet's plane: a point at distance a along the blade
        # is at height a * rise above the lower blade's line.
        rise = np.tan(max(angle, 0.0)) + along[1] / across[1]
        if sheet.name == "paper":
            if rise * length <= below:  # the blades cross beyond their tips
                state.through, state.reach = True, length
                return 0.0, 0.0
            crossing = below / rise
            if crossing < edge:
                return 0.0, 0.0  # the blades meet before the sheet's edge
            state.reach = max(state.reach, crossing)
            state.peak_force = max(state.peak_force, PAPER_CUT_FORCE)
            return float(PAPER_CUT_FORCE * crossing), 0.0
        # Acrylic: the blade's lowest point over the sheet is at its edge; it must stay above
        # the sheet's upper face.
        depth = (below + sheet.thickness) - max(edge, 0.005) * rise
        if depth <= 0 or state.cut:
            return 0.0, 0.0  # clear of it, or bitten through: it no longer resists
        state.pressed = max(state.pressed, depth)
        lever = max(edge, 0.005)
        force = ACRYLIC_STIFFNESS * depth - ACRYLIC_DAMPING * min(speed, 0.0) * lever
        state.peak_force = max(state.peak_force, force)
        if force >= PUSH_FELT:
            state.pushed_s += step
        if force > ACRYLIC_CUT_FORCE:
            state.cut = True
            return 0.0, 0.0
        return float(ACRYLIC_STIFFNESS * depth * lever), ACRYLIC_DAMPING * lever * lever
