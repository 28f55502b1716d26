"""Routed cables → tendons: sites along each cable's path on the bodies it runs through, a wrap
cylinder at every pin it crosses, and a spool carriage per driven joint that closes its loop.

A path point belongs to the last body along its chain whose pin it is past (measured along the
cable where it crosses that pin). At a pin the cable wraps a cylinder of the radius its lane has
from the axis: where it wraps, that radius is its moment arm; where it bowstrings (the other side),
the straight span gives the longer one, as on the printed hand.
"""

from __future__ import annotations

import numpy as np

from handloom.parts.assembly import Assembly, KinematicJoint
from handloom.parts.cables import Cable
from handloom.sim.hardware import CABLE, MOTOR, SPOOL
from handloom.sim.model import MM, SimJoint, SimModelError, SimMotor, SimSite, SimTendon, SimWrap
from handloom.sim.model import Vector as V

MIN_WRAP_RADIUS = 0.5 * MM  # a cable this close to an axis has no arm about it: no wrap
SIDE_SITE_OFFSET = 2 * MM  # the side site sits this far outside its wrap cylinder
MOUNT = "mount"


def _chain(assembly: Assembly, joint: KinematicJoint) -> list[KinematicJoint]:
    """The joints from the palm out to ``joint`` (inclusive)."""
    into = {j.child: j for j in assembly.joints}
    chain = [joint]
    while chain[0].parent in into:
        chain.insert(0, into[chain[0].parent])
    return chain


def _crossing(path: V, joint: KinematicJoint) -> tuple[int, V, V]:
    """The segment of ``path`` (mm) that passes the pin, its direction, and where it crosses
    the plane through the pin across that direction."""
    origin = np.asarray(joint.origin, dtype=np.float64)
    a, b = path[:-1], path[1:]
    d = b - a
    length2 = np.maximum((d * d).sum(axis=1), 1e-12)
    t = np.clip(((origin - a) * d).sum(axis=1) / length2, 0, 1)
    nearest = int(np.argmin(np.linalg.norm(a + t[:, None] * d - origin, axis=1)))
    direction = d[nearest] / np.sqrt(length2[nearest])
    s = float((origin - a[nearest]) @ direction)
    return nearest, direction, a[nearest] + s * direction


def _owners(path: V, chain: list[KinematicJoint], palm: str) -> list[str]:
    owners = []
    crossings = [_crossing(path, j) for j in chain]
    for point in path:
        body = palm
        for joint, (_, direction, _) in zip(chain, crossings, strict=True):
            if (point - joint.origin) @ direction <= 1e-6:
                break
            body = joint.child
        owners.append(body)
    return owners


def _wrap(cable: Cable, joint: KinematicJoint, hinge: SimJoint) -> tuple[int, SimWrap] | None:
    segment, _, point = _crossing(cable.path, joint)
    axis = hinge.axis
    offset = point - joint.origin
    radial = offset - (offset @ axis) * axis
    radius = float(np.linalg.norm(radial)) * MM
    if radius < MIN_WRAP_RADIUS:
        return None
    out = radial / np.linalg.norm(radial)
    name = f"{cable.joint}-{cable.side}-at-{joint.node}"
    side = SimSite(f"{name}-side", joint.parent, hinge.origin + out * (radius + SIDE_SITE_OFFSET))
    return segment, SimWrap(name, joint.parent, hinge.origin, axis, radius, side)


def _polyline(points: list[V]) -> float:
    return float(np.linalg.norm(np.diff(np.array(points), axis=0), axis=1).sum())


def _torque(cable: Cable, joint: KinematicJoint, axis: V) -> float:
    """The torque about the joint's axis of a unit pull on the cable's end (its anchor)."""
    anchor, before = cable.path[-1], cable.path[-2]
    pull = (before - anchor) / np.linalg.norm(before - anchor)
    return float(np.cross(anchor - joint.origin, pull) @ axis)


def tendons_and_motors(
    assembly: Assembly,
    cables: tuple[Cable, ...],
    hinges: tuple[SimJoint, ...],
    palm: str,
) -> tuple[tuple[SimTendon, ...], tuple[SimMotor, ...], tuple[SimSite, ...]]:
    """Both cables of every driven hinge as tendons from its spool, and one motor per loop;
    also the sites on the mount the loops turn around (the spools' far side)."""
    by_node = {j.node: j for j in assembly.joints}
    hinge_of = {h.name: h for h in hinges}
    loops: dict[str, dict[str, Cable]] = {}
    for cable in cables:
        loops.setdefault(cable.joint, {})[cable.side] = cable
    tendons: list[SimTendon] = []
    motors: list[SimMotor] = []
    pulleys: list[SimSite] = []
    for joint_name, sides in sorted(loops.items()):
        hinge = hinge_of.get(joint_name)
        if hinge is None or not hinge.driven:
            continue  # a joint that cannot turn has no loop to drive
        if len(sides) != 2:
            raise SimModelError(f"joint {joint_name}: its cable loop has {len(sides)} side(s)")
        joint = by_node[joint_name]
        a, b = sides.values()
        pull, release = (a, b) if _torque(a, joint, hinge.axis) > 0 else (b, a)
        outward = np.mean(
            [c.path[0] - c.path[1] for c in (pull, release)], axis=0
        )  # out of the wrist
        outward /= np.linalg.norm(outward)
        entry = np.mean([c.path[0] for c in (pull, release)], axis=0) * MM
        spool = entry + outward * SPOOL.offset
        far = SimSite(f"{joint_name}-spool-far", MOUNT, spool + outward * SPOOL.offset)
        pulleys.append(far)
        carriage = SimSite(f"{joint_name}-spool", f"spool-{joint_name}", spool)
        for cable, is_pull in ((pull, True), (release, False)):
            chain = _chain(assembly, joint)
            owners = _owners(cable.path, chain, palm)
            sites = [
                SimSite(f"{joint_name}-{cable.side}-{k}", body, point * MM)
                for k, (point, body) in enumerate(zip(cable.path, owners, strict=True))
            ]
            wraps = [
                w
                for j in chain
                if j.node in hinge_of
                if (w := _wrap(cable, j, hinge_of[j.node])) is not None
            ]
            path: list[SimSite | SimWrap] = [carriage] if is_pull else [carriage, far]
            for k, site in enumerate(sites):
                path.append(site)
                path.extend(w for segment, w in wraps if segment == k)
            if not isinstance(path[-1], SimSite):
                raise SimModelError(f"the {cable.side} cable of {joint_name} ends at a pin")
            rest = _polyline([p.position for p in path if isinstance(p, SimSite)])
            stiffness = CABLE.axial_stiffness / rest
            tendons.append(
                SimTendon(
                    name=f"{joint_name}-{cable.side}",
                    joint=joint_name,
                    side=cable.side,
                    path=tuple(path),
                    stiffness=stiffness,
                    damping=CABLE.damping,
                    pretension=CABLE.pretension,
                )
            )
        own = _wrap(pull, joint, hinge)
        if own is None:
            raise SimModelError(
                f"joint {joint_name}: its {pull.side} cable crosses the pin on its axis, so "
                "it has no moment arm to turn it"
            )
        motors.append(
            SimMotor(
                name=f"motor-{joint_name}",
                joint=joint_name,
                pull=f"{joint_name}-{pull.side}",
                release=f"{joint_name}-{release.side}",
                spool=spool,
                direction=outward,
                radius=SPOOL.radius,
                moment_arm=own[1].radius,
                torque_limit=MOTOR.torque_limit,
                speed_limit=MOTOR.no_load_speed,
                kp=MOTOR.kp,
            )
        )
    return tuple(tendons), tuple(motors), tuple(pulleys)
