"""The dimension table of the built-in components, in millimetres.

The numbers describe a cable-driven hand printed in a carbon-filled nylon (Markforged Onyx) on a
Markforged Mark Two, with 3 mm steel dowel pins and Spectra cable. ``docs/components.md`` explains
each one and why it has the value it has. One frozen instance, :data:`DIMENSIONS`, is the truth for
the component library, the checks and the bill of materials.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Dimensions:
    # Finger: a square section, so a turned joint's faces still coincide with its neighbours'.
    finger_width: float = 20.0  # printed section, both ways
    cage_margin: float = 2.0  # cage section = printed section + 2 × margin (24 mm)
    joint_length: float = 30.0
    phalanx_length: float = 30.0
    solid_length: float = 30.0
    adapter_length: float = 8.0
    tip_length: float = 20.0
    square_tip_length: float = 16.0
    body_length: float = 24.0  # the non-terminal finger body's placeholder
    empty_length: float = 8.0  # the cap on a knuckle that carries no finger
    fork_length: float = 24.0  # each fork cell, along its branch
    fork_splay: float = 30.0  # degrees between neighbouring branches
    fork_wall: float = 4.0  # the fork is hollow: end walls hold the cable lanes
    fork_skin: float = 1.0  # its side walls, outside the outermost lanes
    # Palm: one grid cell per palm part, hollow so cables cross it between bushing holes.
    palm_pitch: float = 40.0
    palm_thickness: float = 20.0  # printed; the cage is as thick as the finger cage (24 mm)
    palm_wall: float = 4.0  # side walls, which hold the bushings
    palm_skin: float = 3.0  # top and bottom walls
    bushing_hole: float = 6.0  # for a PTFE bushing 6 mm outside, 4 mm inside
    mount_wall: float = 5.0  # the wrist's mounting face
    mount_hole: float = 4.0  # for an M3 heat-set insert, four of them: the motor box screws in
    mount_hole_spacing: tuple[float, float] = (28.0, 10.0)  # across, through the thickness
    mount_cable_hole: float = 10.0
    knuckle_wall: float = 6.0  # the knuckle's finger-side wall, where cable lanes start
    knuckle_skin: float = 1.0  # top and bottom, at the far end of the knuckle's hollow: the
    # cables rise from the bushing hole to their lanes inside it
    # Pin joints.
    pin_diameter: float = 3.0  # ISO 2338 steel dowel pin
    pin_hole_clearance: float = 0.15  # radial: the pin turns freely in the printed hole
    print_clearance: float = 0.5  # between printed parts that move against each other
    clevis_plate: float = 4.0  # each outer plate of a joint
    joint_end: float = 5.0  # the plates and the tongue end this far past the pin, square, so
    # every cable lane crosses their end faces at right angles (no knife edges at channel mouths)
    joint_pivot: float = 14.0  # where the pin is, from the joint's proximal face
    knuckle_pivot: float = 24.0  # the adduction knuckle's pin, from its palm face
    joint_range: tuple[float, float] = (0.0, 90.0)  # flexion, degrees
    knuckle_range: tuple[float, float] = (-30.0, 30.0)  # ab/adduction, degrees
    # Cables: two per driven joint, each in its own lane along the finger.
    cable_diameter: float = 0.8  # Spectra
    channel_diameter: float = 1.8
    lane_offsets: tuple[float, float] = (3.5, 8.0)  # lane positions across the section, ±
    anchor_depth: float = 3.0  # a cable's channel stops this far before the joint's distal face
    motor_spool_offset: float = 40.0  # from the wrist's mounting face to a motor's spool
    spool_diameter: float = 20.0
    cable_tie_allowance: float = 30.0  # per cable end, for the knot
    # Pieces start this far inside the part before them, so fused faces are never coplanar
    # (coplanar faces at an angle leave zero-volume slivers in a boolean union).
    mating_overlap: float = 0.01
    # Splitting a palm too large for the printer: dowel pins glued into holes in both faces.
    split_pin_diameter: float = 3.0  # ISO 2338 steel dowel, the joints' stock diameter
    split_pin_length: float = 16.0  # 8 mm into each piece: through the 4 mm wall into a boss
    split_pin_hole_clearance: float = 0.05  # radial: a snug slide fit, the glue fills the rest
    split_pin_hole_extra: float = 0.5  # each hole this much deeper than half the pin: faces close
    split_pin_boss: float = 6.0  # a solid column round each hole, inside the hollow cell
    split_pin_lateral: float = 13.0  # from the face centre along the face, clear of its bushing
    split_pin_height: float = 5.0  # above or below the mid-plane, where the palm's cables run
    # Printing.
    min_wall: float = 0.8
    onyx_density: float = 1.2  # g/cm³
    circle_segments: int = 48

    @property
    def cage_width(self) -> float:
        return self.finger_width + 2 * self.cage_margin

    @property
    def cage_thickness(self) -> float:
        return self.cage_width

    @property
    def pin_hole_diameter(self) -> float:
        return self.pin_diameter + 2 * self.pin_hole_clearance

    @property
    def split_pin_hole_diameter(self) -> float:
        return self.split_pin_diameter + 2 * self.split_pin_hole_clearance


DIMENSIONS = Dimensions()


@dataclass(frozen=True)
class Printer:
    name: str
    build_volume: tuple[float, float, float]  # x, y, z in mm


PRINTERS: dict[str, Printer] = {
    "markforged-mark-two": Printer("Markforged Mark Two", (320.0, 132.0, 154.0)),
    "prusa-mk4": Printer("Prusa MK4", (250.0, 210.0, 220.0)),
    "prusa-mini": Printer("Prusa MINI", (180.0, 180.0, 180.0)),
}
DEFAULT_PRINTER = "markforged-mark-two"
