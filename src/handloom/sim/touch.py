"""Touch sites at the sensing points of the sensor map: where a row fibre crosses a column fibre
on the hand, a thin box on the surface, its z along the outward normal.

Its footprint is three stitch pitches square, centred on the crossing: pressure on the fabric
reaches the crossing through the stitch that holds it and the stitch on each side (a knit
spreads a press over about a stitch each way). Sensing points lie at least a few stitches apart
(5.5 mm, three pitches, on the wing-screw finger), so neighbouring sites never overlap. Its depth
reaches 2 mm either side of the surface, so a contact on the collision hull (up to about a
millimetre proud of a rounded edge) or on the cover lies in it. A point over a joint (its
node's parts are two bodies) has a site on each, summed into its one channel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh

from handloom.sim.model import MM, SimBody, SimModelError, SimTouch

HALF_DEPTH = 2 * MM
FOOTPRINT_PITCHES = 1.5  # half the footprint's side, in stitch pitches


def _pitch(cover: dict[str, Any]) -> float:
    """The larger of a cover's stitch width and course height, in m."""
    gauge = cover["gauge"]
    width = 100.0 / float(gauge["stitches_per_10cm"])
    height = 100.0 / float(gauge["courses_per_10cm"])
    return max(width, height) * MM


def _nearest_body(position: np.ndarray, candidates: list[SimBody]) -> SimBody:
    best, distance = candidates[0], np.inf
    for body in candidates:
        query = trimesh.proximity.ProximityQuery(body.mesh)
        d = float(abs(query.signed_distance((position - body.origin)[None])[0]))
        if d < distance:
            best, distance = body, d
    return best


def touch_sites(sensor_map: dict[str, Any], bodies: tuple[SimBody, ...]) -> tuple[SimTouch, ...]:
    covers = {c["name"]: c for c in sensor_map["covers"]}
    out = []
    for point in sensor_map["points"]:
        node = str(point["node"])
        candidates = [b for b in bodies if node in b.nodes]
        if not candidates:
            raise SimModelError(
                f"sensing point of cover {point['cover']} at row channel "
                f"{point['row_channel']}, column channel {point['column_channel']}: its node "
                f"{node} is in no printed part"
            )
        position = np.asarray(point["position"], dtype=np.float64) * MM
        normal = np.asarray(point["normal"], dtype=np.float64)
        nearest = _nearest_body(position, candidates)
        half = FOOTPRINT_PITCHES * _pitch(covers[point["cover"]])
        name = f"touch-r{point['row_channel']}-c{point['column_channel']}"
        # At a joint the crossing lies over both parts (the plates and the tongue): the fabric
        # feels a press on either, so each gets a site, and the read-out sums them.
        for body in [nearest, *(b for b in candidates if b is not nearest)]:
            out.append(
                SimTouch(
                    name=name if body is nearest else f"{name}-on-{body.name}",
                    body=body.name,
                    position=position,
                    normal=normal / np.linalg.norm(normal),
                    half_size=(half, half, HALF_DEPTH),
                    row_channel=int(point["row_channel"]),
                    column_channel=int(point["column_channel"]),
                    cover=str(point["cover"]),
                )
            )
    return tuple(out)
