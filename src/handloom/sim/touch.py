"""Touch sites at the sensing points of the sensor map: where a row fibre crosses a column fibre
on the hand, a thin box on the surface, its z along the outward normal.

Its footprint is two stitch pitches square, centred on the crossing: pressure on the fabric
reaches the crossing through the stitch that holds it and half of each neighbour (a knit spreads
a press over about a stitch each way), and sensing points are at least a few stitches apart, so
neighbouring sites never overlap. Its depth reaches 2 mm either side of the surface, so a contact
on the collision hull (up to about a millimetre proud of a rounded edge) or on the cover lies in it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh

from handloom.sim.model import MM, SimBody, SimModelError, SimTouch

HALF_DEPTH = 2 * MM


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
        body = _nearest_body(position, candidates)
        half = _pitch(covers[point["cover"]])
        out.append(
            SimTouch(
                name=f"touch-r{point['row_channel']}-c{point['column_channel']}",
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
