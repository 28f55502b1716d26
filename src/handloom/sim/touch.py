"""Touch sites at the sensing points of the sensor map: where a row fibre crosses a column fibre
on the hand, a thin box on the surface, its z along the outward normal.

A knitted cover is soft: an object pressing its ~2 mm of knit against the rigid finger makes a
contact patch several millimetres across (a 22 mm-radius shell indenting the knit 1 mm presses a
patch of radius √(2·R·δ) ≈ 6.6 mm), and a row or column fibre is continuous, so a press anywhere
within a patch's reach of a crossing loads that crossing. Each site's footprint therefore tiles
its cover's sensed area: it reaches half-way to the nearest other sensing point of its cover in
each direction along the surface (its x toward the nearest one, its y across), so neighbouring
sites meet and never overlap, and a press loads the crossing it is nearest to. It reaches at most
:data:`PATCH_RADIUS` from the crossing (a press farther than a patch's radius does not reach it)
and at least :data:`FOOTPRINT_PITCHES` stitch pitches (the stitch that holds the crossing and one
each side, what a press on a point itself spreads over). Its depth reaches 2 mm either side of
the surface, so a contact on the collision hull (up to about a millimetre proud of a rounded
edge) or on the cover lies in it. A point over a joint (its node's parts are two bodies) has a
site on each, summed into its one channel. A plain cover (no sensing stitches) has no sites.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh

from handloom.discrete import first_least_of
from handloom.sim.model import MM, SimBody, SimModelError, SimTouch

HALF_DEPTH = 2 * MM
FOOTPRINT_PITCHES = 1.5  # the least half side of a footprint, in stitch pitches
PATCH_RADIUS = 6 * MM  # the most: a 20 mm-radius object pressing 2 mm of knit 1 mm deep


def _pitch(cover: dict[str, Any]) -> float:
    """The larger of a cover's stitch width and course height, in m."""
    gauge = cover["gauge"]
    width = 100.0 / float(gauge["stitches_per_10cm"])
    height = 100.0 / float(gauge["courses_per_10cm"])
    return max(width, height) * MM


def _nearest_body(position: np.ndarray, candidates: list[SimBody]) -> SimBody:
    distances = [
        float(abs(trimesh.proximity.ProximityQuery(body.mesh).signed_distance(
            (position - body.origin)[None])[0]))
        for body in candidates
    ]  # fmt: skip
    # a point as near two bodies (on a joint) goes to the first, whatever the last bit
    return candidates[first_least_of(distances, f"the body of the touch site at {position}")]


def _footprints(
    positions: np.ndarray, normals: np.ndarray, least: float
) -> list[tuple[np.ndarray, float, float]]:
    """Each point's in-surface x axis and half sides (m): half-way to the nearest other point
    along x (its direction) and to the nearest one across (y), within [least, PATCH_RADIUS]."""
    out = []
    for i, (p, n) in enumerate(zip(positions, normals, strict=True)):
        offsets = np.delete(positions, i, axis=0) - p
        tangent = offsets - np.outer(offsets @ n, n)
        if len(tangent) == 0 or np.linalg.norm(tangent, axis=1).min() < 1e-9:
            along = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            out.append((along / np.linalg.norm(along), PATCH_RADIUS, PATCH_RADIUS))
            continue
        distances = np.linalg.norm(tangent, axis=1)
        along = tangent[int(distances.argmin())] / distances.min()
        across = np.cross(n, along)
        x, y = np.abs(tangent @ along), np.abs(tangent @ across)
        half_x = min(PATCH_RADIUS, max(least, distances.min() / 2))
        beside = y >= x  # neighbours nearer the y axis than the x axis bound the y side
        half_y = (
            PATCH_RADIUS if not beside.any() else min(PATCH_RADIUS, max(least, y[beside].min() / 2))
        )
        out.append((along, half_x, half_y))
    return out


def touch_sites(sensor_map: dict[str, Any], bodies: tuple[SimBody, ...]) -> tuple[SimTouch, ...]:
    covers = {c["name"]: c for c in sensor_map["covers"]}
    footprint: dict[int, tuple[np.ndarray, float, float]] = {}
    for cover in covers:
        mine = [i for i, p in enumerate(sensor_map["points"]) if p["cover"] == cover]
        if not mine:  # a plain cover (no sensing stitches) has no sites
            continue
        positions = np.array([sensor_map["points"][i]["position"] for i in mine], float) * MM
        normals = np.array([sensor_map["points"][i]["normal"] for i in mine], float)
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        least = FOOTPRINT_PITCHES * _pitch(covers[cover])
        footprint.update(zip(mine, _footprints(positions, normals, least), strict=True))
    out = []
    for index, point in enumerate(sensor_map["points"]):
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
        along, half_x, half_y = footprint[index]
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
                    half_size=(half_x, half_y, HALF_DEPTH),
                    along=along,
                    row_channel=int(point["row_channel"]),
                    column_channel=int(point["column_channel"]),
                    cover=str(point["cover"]),
                )
            )
    return tuple(out)
