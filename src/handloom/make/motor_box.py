"""The motor box in the fabrication package: its printed parts, its checks (the servos on their
tracks, the cables' bends and clear ways), its bill of materials and its assembly steps.

The geometry is ``parts/box_layout.py`` (where the servos and cables go) and
``parts/box_solids.py`` (the solids); ``docs/motor-box.md`` explains the design."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import trimesh

from handloom.make.bom import BomRow
from handloom.make.render import GREY, YELLOW, Colour
from handloom.parts import solids
from handloom.parts.assembly import Assembly
from handloom.parts.box_layout import (
    FACE_Y,
    BoxCable,
    BoxLayout,
    bend_radii,
    cable_path,
    layout_box,
)
from handloom.parts.box_mount import (
    IN_PLANE,
    NECK_DROP,
    TIER_GAP,
    BoxMount,
    jog_path,
    min_depth,
    neck_solid,
)
from handloom.parts.box_solids import (
    BoxSolids,
    box_solids,
    servo_envelope,
    swept_envelope,
    wrist_holes,
)
from handloom.parts.box_split import split_box
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.cables import Cable
from handloom.parts.checks import INTERSECTION_TOLERANCE, intersections, lay_flat
from handloom.parts.component_geometry import PALM_Z
from handloom.parts.dimensions import DIMENSIONS, Printer
from handloom.parts.frames import apply
from handloom.parts.motor_specs import (
    BOX,
    HORN_SCREW,
    PALM_INSERT,
    PALM_SCREW,
    SERVO,
    STRAP_SCREW,
    Flange,
)
from handloom.parts.print_parts import PartsResult, PrintPart, to_trimesh
from handloom.parts.solids import Solid

BOX_PART = "motor-box"
KNUCKLE_SIDES = {"flexor": "positive", "extensor": "negative", "positive": "flexor",
                 "negative": "extensor"}  # fmt: skip


def groove_of(side: str) -> str:
    """The spool groove (``flexor``/``extensor``) a cable of this side runs in."""
    return side if side in ("flexor", "extensor") else KNUCKLE_SIDES[side]


@dataclass(frozen=True)
class MotorBox:
    flange: Flange
    layout: BoxLayout
    parts: tuple[PrintPart, ...]  # the box, then a strap and a spool per servo
    cables: tuple[BoxCable, ...]  # at rest, in the layout's order (flexor, extensor)
    pins: tuple[Solid, ...]  # the dowel pins across a split box's cut (none if it fits whole)
    servos: dict[str, Solid]  # each servo with its spool at rest, by joint
    swept: dict[str, Solid]  # each servo over its whole travel
    turns: tuple[float, ...]  # each spool's horn screws, turned
    placement: np.ndarray  # the box's frame (the layout's) → the hand's
    mount: BoxMount  # the box's frame in the wrist's: under the wrist face, or behind the palm
    wrist: np.ndarray  # the wrist's frame → the hand's


def _moved(solid: Solid, placement: np.ndarray) -> Solid:
    return solid.transform(np.asarray(placement)[:3, :].tolist())


def _hand_vertices(parts: PartsResult, from_hand: np.ndarray) -> np.ndarray:
    """Every vertex of the hand's printed parts, in the wrist's frame."""
    points = [np.asarray(p.solid.to_mesh().vert_properties)[:, :3] for p in parts.parts]
    return apply(from_hand, np.vstack(points)) if points else np.zeros((0, 3))


def _bounds(made: BoxSolids) -> tuple[np.ndarray, np.ndarray]:
    boxes = np.array([s.bounding_box() for s in (made.box, *made.spools, *made.straps)])
    return boxes[:, :3].min(axis=0), boxes[:, 3:].max(axis=0)


def _in_the_way(hand: np.ndarray, made: BoxSolids) -> bool:
    """Does any of the hand reach into the box laid right under the wrist face?"""
    lo, hi = _bounds(made)
    inside = np.all((hand > lo + 0.01) & (hand < hi - 0.01), axis=1)
    return bool(np.any(inside & (hand[:, 1] < FACE_Y - 0.01)))


def wrist_cables(assembly: Assembly, parts: PartsResult) -> tuple[np.ndarray, tuple[Cable, ...]]:
    """The wrist's placement in the hand, and every routed cable in the wrist's frame (the
    frame the box is laid out in)."""
    wrist = next(p for p in assembly.placed.values() if p.node.parent is None)
    to_wrist_hand = np.asarray(wrist.placement, dtype=np.float64)
    from_hand = np.asarray(np.linalg.inv(to_wrist_hand), dtype=np.float64)
    local = tuple(
        Cable(c.joint, c.side, apply(from_hand, c.path), c.nodes) for c in parts.routing.cables
    )
    return to_wrist_hand, local


def motor_box(assembly: Assembly, parts: PartsResult, flange: Flange, printer: Printer) -> MotorBox:
    """The box for the design: one servo per driven joint, right under the wrist face or, where
    the hand reaches down there, in a tier behind the palm on a neck (``parts/box_mount``);
    cut into as many pieces as ``printer`` needs, pinned together."""
    to_wrist_hand, local = wrist_cables(assembly, parts)
    from_hand = np.asarray(np.linalg.inv(to_wrist_hand), dtype=np.float64)
    joints = [j.node for j in assembly.joints if j.driven]
    layout = layout_box(joints, local)
    made = box_solids(layout, flange)
    mount = IN_PLANE
    hand = _hand_vertices(parts, from_hand)
    if _in_the_way(hand, made):
        first = BoxMount(NECK_DROP, min_depth())
        jog = float(np.linalg.norm(np.diff(jog_path(0.0, 0.0, first), axis=0), axis=1).sum())
        layout = layout_box(joints, local, extra_length=2 * jog)
        made = box_solids(layout, flange)
        top = float(_bounds(made)[1][2])
        lowest = float(hand[:, 2].min()) if len(hand) else -PALM_Z
        mount = BoxMount(NECK_DROP, max(min_depth(), top - lowest + TIER_GAP))
        neck = _moved(neck_solid(mount, wrist_holes()), np.linalg.inv(mount.matrix()))
        made = replace(made, box=solids.union([made.box, neck]))
    to_hand = to_wrist_hand @ mount.matrix()
    named = [PrintPart(BOX_PART, _moved(made.box, to_hand), (BOX_PART,))]
    pins: list[Solid] = []
    if lay_flat(to_trimesh(made.box), printer) is None:
        pieces, local_pins = split_box(made.box, layout, flange, printer, mount)
        named = [
            PrintPart(f"{BOX_PART}-{name}", _moved(piece, to_hand), (BOX_PART,))
            for name, piece in pieces
        ]
        pins = [_moved(p, to_hand) for p in local_pins]
    for motor, strap, spool in zip(layout.motors, made.straps, made.spools, strict=True):
        named.append(PrintPart(f"strap-{motor.joint}", _moved(strap, to_hand), ("strap",)))
        named.append(PrintPart(f"spool-{motor.joint}", _moved(spool, to_hand), ("spool",)))
    # A knuckle's cables are its positive and negative ones: they take the spool's flexor and
    # extensor grooves.
    named_as = {c.joint for c in parts.routing.cables if c.side in ("positive", "negative")}
    cables = []
    for motor in layout.motors:
        for side in ("flexor", "extensor"):
            c = cable_path(motor, side)
            name = KNUCKLE_SIDES[side] if motor.joint in named_as else side
            path = apply(to_wrist_hand, through_neck(c.path, mount))
            cables.append(BoxCable(c.joint, name, path, c.anchor_points))
    return MotorBox(
        flange,
        layout,
        tuple(named),
        tuple(cables),
        tuple(pins),
        {m.joint: _moved(servo_envelope(m, layout, 0.0), to_hand) for m in layout.motors},
        {m.joint: _moved(swept_envelope(m, layout), to_hand) for m in layout.motors},
        made.screw_circle_turns,
        to_hand,
        mount,
        to_wrist_hand,
    )


def through_neck(path: np.ndarray, mount: BoxMount) -> np.ndarray:
    """A cable's way in the box's frame, into the wrist's frame and on through the neck to
    the palm's wrist face."""
    moved = apply(mount.matrix(), path)
    if not mount.tiered:
        return moved
    jog = jog_path(float(path[-1, 0]), float(path[-1, 2]), mount)
    return np.vstack([moved[:-1], jog])


def box_problems(box: MotorBox, hand: dict[str, Solid]) -> list[str]:
    """Every way the box falls short: a servo that hits another, a wall or a hand part
    anywhere on its track; a cable bent tighter than the minimum or running through material
    at either end of its servo's travel."""
    found = []
    printed = {p.name: p.solid for p in box.parts}
    for a, b, v in intersections(box.swept):
        found.append(f"the servos of {a} and {b} meet on their tracks ({v:.3g} mm³)")
    pinned = printed | {f"box pin {i}": p for i, p in enumerate(box.pins, 1)}
    for a, b, v in intersections(pinned):
        found.append(f"motor box parts {a} and {b} overlap by {v:.3g} mm³")
    for joint, swept in box.swept.items():
        others = pinned | hand
        for name, v in _overlaps(swept, others, exclude=f"spool-{joint}"):
            found.append(f"the servo of {joint} runs into {name} on its track ({v:.3g} mm³)")
    motors = {m.joint: m for m in box.layout.motors}
    for cable in box.cables:
        least = float(bend_radii(cable.path).min()) if len(cable.path) > 2 else np.inf
        if least < BOX.min_bend_radius - 1e-6:
            found.append(
                f"the {cable.side} cable of {cable.joint} bends at {least:.2f} mm radius in the "
                f"motor box (minimum {BOX.min_bend_radius:g} mm)"
            )
        solids = {n: s for n, s in printed.items() if n != f"spool-{cable.joint}"}
        solids |= {f"servo {j}": s for j, s in box.servos.items() if j != cable.joint}
        solids |= hand
        probe = Cable(cable.joint, cable.side, cable.path, ("motor box",))
        for _, _, part, v in blocked_cables((probe,), solids):
            found.append(
                f"the {cable.side} cable of {cable.joint} runs through {part} ({v:.3g} mm³)"
            )
        # Slid back to the end of its track, the servo's cable must still run clear.
        motor = motors[cable.joint]
        far = cable_path(motor, groove_of(cable.side), motor.travel)
        probe = Cable(cable.joint, cable.side, _hand_from_box(box, far), ("motor box",))
        rest = {n: s for n, s in printed.items() if not n.startswith("spool-")}
        for _, _, part, v in blocked_cables((probe,), rest):
            found.append(
                f"the {cable.side} cable of {cable.joint}, its servo slid back "
                f"{motor.travel:g} mm, runs through {part} ({v:.3g} mm³)"
            )
    return found


def _hand_from_box(box: MotorBox, far: BoxCable) -> np.ndarray:
    """``far``'s path past its anchor, from the wrist's frame into the hand's."""
    return apply(box.wrist, through_neck(far.path, box.mount)[far.anchor_points :])


def _overlaps(solid: Solid, others: dict[str, Solid], exclude: str) -> list[tuple[str, float]]:
    box = np.array(solid.bounding_box())
    found = []
    for name, other in others.items():
        if name == exclude:
            continue
        ob = np.array(other.bounding_box())
        if np.any(np.maximum(box[:3], ob[:3]) >= np.minimum(box[3:], ob[3:])):
            continue
        v = float((solid ^ other).volume())
        if v > INTERSECTION_TOLERANCE:
            found.append((name, v))
    return found


def box_rows(box: MotorBox) -> list[BomRow]:
    """The box's stock parts: screws, inserts, pins. (Its printed parts are listed with the
    hand's; the servos are the hand's motor row.)"""
    f, n = box.flange, len(box.layout.motors)
    rows = [
        BomRow(PALM_SCREW, "screw", 4, notes="palm's wrist face to the motor box's wrist plate"),
        BomRow(
            PALM_INSERT,
            "insert",
            4 + 2 * n,
            notes="4 pressed into the palm's wrist face (its 4.0 mm holes)"
            + (f", 2 into each strap's posts ({2 * n})" if n else ""),
        ),
        BomRow(
            f"socket head screw ISO 4762 {f.thread} × {f.screw_length:g}",
            "screw",
            f.screws,
            notes=f"the box's back plate to the arm: {f.name}",
        ),
    ]
    if box.pins:
        rows.append(
            BomRow(
                f"dowel pin ISO 2338 {DIMENSIONS.split_pin_diameter:g} m6 × "
                f"{DIMENSIONS.split_pin_length:g} mm, steel",
                "pin",
                len(box.pins),
                length_mm=DIMENSIONS.split_pin_length,
                notes="line up the two halves of the motor box (too large to print whole)"
                if sum(p.name.startswith(BOX_PART) for p in box.parts) == 2
                else "line up the pieces of the motor box (too large to print whole)",
            )
        )
    if f.pin:
        rows.append(
            BomRow(
                f"dowel pin ISO 2338 {f.pin:g} m6 × 10 mm, steel",
                "pin",
                1,
                length_mm=10.0,
                notes="locates the back plate on the flange's pin hole",
            )
        )
    if n:
        rows.append(BomRow(STRAP_SCREW, "screw", 2 * n, notes="one strap across each servo"))
        by_length: dict[float, list[str]] = {}
        for m in box.layout.motors:
            height = box.layout.spool_top(m) - box.layout.spool_bottom
            length = float(_stock_length(height + 2.5))
            by_length.setdefault(length, []).append(m.joint)
        for length, joints in sorted(by_length.items()):
            rows.append(
                BomRow(
                    HORN_SCREW.replace("× 6", f"× {length:g}"),
                    "screw",
                    BOX.spool_screws * len(joints),
                    length_mm=length,
                    notes=f"{BOX.spool_screws} through each spool into its horn: "
                    + " ".join(joints),
                )
            )
    return rows


def _stock_length(needed: float) -> int:
    return next(n for n in (6, 8, 10, 12, 16, 20, 25) if n >= needed)


def box_steps(box: MotorBox, picture: bool) -> list[str]:
    f = box.flange
    steps = [
        "Press the 4 M3 heat-set inserts into the palm's wrist face with a soldering iron "
        "(about 230 °C for Onyx), flush with the face."
    ]
    pieces = [p.name for p in box.parts if p.name.startswith(BOX_PART)]
    if box.pins and len(pieces) == 2:
        steps.append(
            f"Join the motor box's two halves: press the {len(box.pins)} dowel pins halfway into "
            "the left half's holes on the cut face and push the right half on (a drop of epoxy "
            "in each hole holds them; the palm's and the flange's screws hold the halves)."
        )
    elif box.pins:
        necks = [name for name in pieces if "-neck" in name]
        outer = len(pieces) - len(necks) > 2
        steps.append(
            f"Join the motor box's {len(pieces)} pieces ({', '.join(pieces)}): the two middle "
            "ones at their straight cut (4 dowel pins in the back and wrist plates)"
            + (
                ", then each outer piece to its neighbour through the feet under the floor "
                "(3 dowel pins a cut)"
                if outer
                else ""
            )
            + (
                ", then each piece of the neck onto the one below it through the two lugs "
                "beside the neck (a dowel pin along the neck in each)"
                if necks
                else ""
            )
            + ", a drop of epoxy in every hole; press each pin halfway into one piece and push "
            "the next on. The palm's and the flange's screws hold the middle pieces, the pins "
            "and glue the others."
        )
    if box.layout.motors:
        steps.append(
            "Press 2 M3 heat-set inserts into the top of each pair of posts in the motor box."
        )
        for m, turn in zip(box.layout.motors, box.turns, strict=True):
            steps.append(
                f"Servo of {m.joint}: set it to its middle position (2048), screw spool-{m.joint} "
                f"on its horn ({BOX.spool_screws} M2 screws through the spool's two holes into "
                f"two opposite horn holes, {turn:.0f}° round from the layout's zero) and lay it "
                "in its track, horn up and toward the palm, pushed right to the front."
            )
        if box.mount.tiered:
            steps.append(
                "The box sits behind the palm, on a neck: pass each joint's two cables down "
                "through the wrist's cable hole, along the neck's channel (each cable keeps its "
                "place in the bundle through the channel's S-bend) and through the slot in the "
                "box's wrist plate, then screw the palm's wrist face to the neck's top plate: "
                "4 × M3 × 12 from under the plate into the inserts."
            )
        else:
            steps.append(
                "Pass each joint's two cables down through the wrist's cable hole and the slot "
                "in the box's wrist plate, then screw the palm's wrist face to the wrist plate: "
                "4 × M3 × 12 from inside the box into the inserts."
            )
        steps.append(
            "For each cable: lay its end in its spool's anchor slot from the groove, knot it in "
            "the knot pocket, wind it "
            f"{_wraps(box)} round its groove (the joint straight) and on straight to the slot "
            "under the palm, where it wraps the slot's rounded edge (never a corner): the "
            "flexor in the lower groove, the extensor in the upper."
        )
        steps.append(
            "Tension each loop: with its strap loose, pull the servo back along its track with "
            "a luggage scale hooked round the case until it reads 4-6 kg (40-60 N: 20-30 N in "
            f"each of its two cables), then screw the strap down (2 × M3 × 10). Each track "
            f"allows {min(m.travel for m in box.layout.motors):g} mm or more of travel; retension "
            "after the first hour of use, when the knots have settled."
        )
    else:
        steps.append(
            "Screw the palm's wrist face to the box's wrist plate: 4 × M3 × 12 from inside the "
            "box into the inserts."
        )
    steps.append(
        f"Mount the box on the arm: its back plate on the arm's flange ({f.name})"
        + (", centred by its spigot" if f.spigot else "")
        + (f" and the {f.pin:g} mm dowel pin" if f.pin else "")
        + f", {f.screws} × {f.thread} × {f.screw_length:g} from inside the box."
        + (" ![the motor box](images/motor-box.png)" if picture else "")
    )
    return steps


def _wraps(box: MotorBox) -> str:
    turns = sorted({w for m in box.layout.motors for w in m.wraps})
    if len(turns) == 1:
        return f"{turns[0]:.0f}°"
    return f"{turns[0]:.0f}° to {turns[-1]:.0f}° (report.json gives each)"


def box_mass_g(box: MotorBox) -> float:
    """The box at the arm's wrist: its printed parts (Onyx, by volume) and its servos."""
    printed = sum(float(p.solid.volume()) for p in box.parts) * DIMENSIONS.onyx_density / 1000
    return printed + SERVO.mass_g * len(box.layout.motors)


def box_report(box: MotorBox) -> dict[str, object]:
    return {
        "flange": box.flange.key,
        "mass_g": round(box_mass_g(box), 1),
        "servo": SERVO.name,
        "min_bend_radius_mm": BOX.min_bend_radius,
        "motors": [
            {
                "joint": m.joint,
                "side": "left" if m.side < 0 else "right",
                "track_angle_deg": round(m.angle, 2),
                "travel_mm": m.travel,
                "cable_planes_mm": [round(z, 3) for z in m.planes],
                "wraps_deg": list(m.wraps),
            }
            for m in box.layout.motors
        ],
        "cables": [
            {
                "joint": c.joint,
                "side": c.side,
                "length_mm": round(c.length, 1),
                "min_bend_radius_mm": round(float(bend_radii(c.path).min()), 3),
            }
            for c in box.cables
        ],
        "parts": [p.name for p in box.parts],
        "placement": "behind the palm" if box.mount.tiered else "under the wrist",
        "neck_drop_mm": round(box.mount.drop, 2),
        "tier_depth_mm": round(box.mount.depth, 2),
        "pieces": sum(p.name.startswith(BOX_PART) for p in box.parts),
    }


SERVO_COLOUR: Colour = (0.15, 0.15, 0.17)
CABLE_COLOUR: Colour = (0.85, 0.2, 0.15)


def box_meshes(box: MotorBox | None) -> list[tuple[str, trimesh.Trimesh, Colour]]:
    """The box's printed parts (yellow), its servos (black) and its cables (red), named, for
    hand.glb and the pictures."""
    if box is None:
        return []
    out: list[tuple[str, trimesh.Trimesh, Colour]] = [(p.name, p.mesh(), YELLOW) for p in box.parts]
    out += [(f"servo {j}", to_trimesh(s), SERVO_COLOUR) for j, s in box.servos.items()]
    out += [(f"box pin {i}", to_trimesh(p), GREY) for i, p in enumerate(box.pins, 1)]
    for c in box.cables:
        pieces = [
            trimesh.creation.cylinder(radius=0.5, segment=(a, b), sections=8)
            for a, b in zip(c.path[:-1], c.path[1:], strict=True)
            if np.linalg.norm(b - a) > 1e-6
        ]
        tube = trimesh.util.concatenate(pieces)
        assert isinstance(tube, trimesh.Trimesh)
        out.append((f"box cable {c.joint} {c.side}", tube, CABLE_COLOUR))
    return out


__all__ = ["GREY", "MotorBox", "box_meshes", "motor_box"]
