"""The numbers of the motor box: the servo it holds, the arm flanges it mounts on, and the box's
own walls, tracks and cable guides, in millimetres, each with where it comes from.

``docs/motor-box.md`` lists them; change a number here and there together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from handloom.errors import HandloomError
from handloom.parts.dimensions import DIMENSIONS as D


@dataclass(frozen=True)
class ServoSpec:
    """The Dynamixel XM430-W350 (ROBOTIS e-Manual, XM430-W350 specifications: W × H × D
    28.5 × 46.5 × 34 mm, 82 g). The servo lies on its back with its horn up (+z); the case's
    long side (H) runs along its track, the horn at the end nearer the palm."""

    name: str = "Dynamixel XM430-W350"
    width: float = 28.5  # W, across the track
    length: float = 46.5  # H, along the track
    depth: float = 34.0  # D, along the horn's axis
    mass_g: float = 82.0
    # Not in the e-Manual's table, read off its dimension drawing: check them against the
    # drawing of your servo before printing (the spool and the track depend on them).
    horn_from_end: float = 13.5  # the horn's axis from the case's horn end
    horn_height: float = 3.0  # the horn's face above the case
    horn_screw_circle: float = 16.0  # the horn's tapped holes (M2) lie on this circle
    horn_screws: int = 4


@dataclass(frozen=True)
class Flange:
    """A robot tool flange the box's back plate mounts on (ISO 9409-1 names it by pitch
    circle, screw count and thread)."""

    key: str
    name: str
    pitch_circle: float  # of the screws
    screws: int
    thread: str  # "M6"
    clearance: float  # the screws' clearance hole in the back plate
    screw_length: float  # through the 8 mm back plate into the flange's threads
    spigot: float  # diameter of the centring spigot that fits the flange's recess; 0: none
    spigot_height: float
    pin: float  # diameter of the locating dowel pin on the pitch circle; 0: none
    outer: float  # the flange's outside diameter (the back plate is at least this large)


FLANGES: dict[str, Flange] = {
    # Universal Robots UR3/UR5/UR10 tool flange (UR user manual, tool flange drawing):
    # 4 × M6 on a 50 mm circle, a Ø31.5 H7 centring recess and a Ø6 H7 pin hole, Ø63 outside.
    "iso-9409-1-50-4-M6": Flange(
        "iso-9409-1-50-4-M6",
        "ISO 9409-1-50-4-M6 (UR3, UR5, UR10 tool flange)",
        50.0,
        4,
        "M6",
        6.6,
        14.0,
        31.4,
        3.0,
        6.0,
        63.0,
    ),
    # The smaller ISO 9409-1 flange (for example the Franka Emika Panda's): 4 × M5 on 31.5 mm.
    "iso-9409-1-31.5-4-M5": Flange(
        "iso-9409-1-31.5-4-M5",
        "ISO 9409-1-31.5-4-M5",
        31.5,
        4,
        "M5",
        5.5,
        12.0,
        20.0,
        3.0,
        5.0,
        40.0,
    ),
    # A plain plate: four M6 clearance holes on a 60 mm square (a 84.9 mm circle), no spigot,
    # for a bench clamp, an aluminium profile or an adapter plate of your own.
    "plate": Flange(
        "plate",
        "plain plate, 4 × M6 on a 60 mm square",
        84.85,
        4,
        "M6",
        6.6,
        14.0,
        0.0,
        0.0,
        0.0,
        96.0,
    ),
}
DEFAULT_FLANGE = "iso-9409-1-50-4-M6"


class UnknownFlange(HandloomError):
    """A flange the box does not know."""


def flange_named(key: str) -> Flange:
    if key not in FLANGES:
        raise UnknownFlange(f"unknown flange '{key}': choose one of {', '.join(FLANGES)}")
    return FLANGES[key]


@dataclass(frozen=True)
class BoxSpec:
    floor: float = 4.0  # the floor the servos lie on
    wall: float = 4.0  # the rim round the box
    wrist_plate: float = 8.0  # the plate the palm's wrist face screws to, holding the guide
    back_plate: float = 8.0  # the plate the arm's flange screws to
    # The cable guide: a slot in the wrist plate under the palm's 10 mm cable hole whose two
    # long edges are rounded to this radius on the servos' side; each cable wraps one edge.
    guide_radius: float = 6.0
    guide_slot: float = 1.5  # half width of the slot across its rounded edges
    # Spectra/Dyneema (UHMWPE) line: the rope makers' rule is a sheave at least 8 to 10 times
    # the line's diameter; 5 mm is a 10 mm bend diameter, 12.5 × the 0.8 mm cable.
    min_bend_radius: float = 5.0
    cable_pitch: float = 1.6  # between neighbouring cables on one guide edge, if they fit
    cable_pitch_min: float = D.cable_diameter + 0.3
    # The tracks: two rails either side of each servo; a flat strap across the servo screws
    # into heat-set inserts in two posts on the rails, which stop short of the servo's top.
    rail_width: float = 3.0
    rail_height: float = 4.0
    slide_clearance: float = 0.4  # each side, between the servo and its rails
    motor_gap: float = 2.0  # between one track's rails and the next's, at the closest
    strap_width: float = 8.0  # along the track
    strap_bar: float = 5.0  # its bar's thickness over the servo
    strap_gap: float = 0.5  # posts below the servo's top: tightened, the bar presses the servo
    post: float = 7.0  # square posts, each holding one insert
    # The spool on each horn: one groove per cable, each cable anchored in a curved channel.
    spool_flange: float = 13.0  # radius
    spool_lip: float = 1.5  # the flange above the top groove and below the bottom one
    groove_width: float = 1.2
    anchor_channel: float = 1.2  # diameter
    knot_pocket: float = 4.0  # diameter of the hole the knot sits in
    anchor_turn: float = 90.0  # degrees the anchor channel bends in from the groove
    spool_screws: int = 2  # of the horn's holes, two opposite ones: clear of both anchors
    wrap_degrees: float = 200.0  # the cable's wrap on its spool at rest: the joint's whole
    # travel (90° of flexion on an 8 mm lane is 12.6 mm of cable, 72° of spool) and more
    # Layout: each servo's cable bends round its guide edge by its track's angle to the palm.
    min_angle: float = 8.0  # degrees
    max_angle: float = 60.0
    screw_head_room: float = 12.0  # between the servos and the back plate, for the screws
    # Travel: the cable's stretch at the top of the paper's 20-30 N, its knots settling and
    # the line's bedding-in, each taken up by sliding the servo; never less than min_travel.
    min_travel: float = 10.0
    knot_take_up: float = 4.0  # per knot, two knots per loop
    bedding_in: float = 0.01  # of the loop's length: a new braided line lengthens under load
    tension: float = 30.0  # N per cable, the paper's upper bound
    # Cable stiffness as the simulation takes it (sim/hardware.py): EA = 100 GPa × ½ × area.
    cable_stiffness: float = 100e3 * 0.5 * math.pi * (D.cable_diameter / 2) ** 2  # N

    @property
    def cable_radius(self) -> float:
        return D.cable_diameter / 2


SERVO = ServoSpec()
BOX = BoxSpec()
# Heat-set inserts and screws (the bill of materials names them).
PALM_SCREW = "socket head screw ISO 4762 M3 × 12"
PALM_INSERT = "heat-set insert M3, 4 mm long, for a 4.0 mm hole"
STRAP_SCREW = "socket head screw ISO 4762 M3 × 10"
INSERT_HOLE = 4.0  # the inserts' hole, in the palm's wrist face and the straps' posts
INSERT_DEPTH = 5.0
HORN_SCREW = "socket head screw ISO 4762 M2 × 6"
