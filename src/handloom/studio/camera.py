"""Where a tab's camera looks: the whole hand, with a margin, left of the panel. Pure functions of
the hand's control points (mm) and a camera's pose, so each tab's view frames its own camera."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from handloom.studio.scene import SCALE

PANEL_FREE = 0.5  # of the view's half width, each side of its centre, that the panel leaves
START_SIDE = np.array([0.0, -0.35, 0.94])  # a new tab looks from the palm side and below


def hand_box(points: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The hand's bounds (m): its cage (``points``, mm), which holds every part."""
    scaled = points * SCALE
    return scaled.min(axis=0), scaled.max(axis=0)


def framing(
    points: NDArray[np.float64], direction: NDArray[np.float64], fov: float, aspect: float = 1.6
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Where a camera looking along ``-direction`` with the vertical field of view ``fov``
    (radians) sees the whole hand, with a margin: (look at, position)."""
    lo, hi = hand_box(points)
    centre, radius = (lo + hi) / 2, 0.5 * float(np.linalg.norm(hi - lo)) + 0.005
    # the panel covers the right quarter of the page: fit the narrower of the two angles
    half = min(fov / 2, np.arctan(np.tan(fov / 2) * aspect * PANEL_FREE))
    distance = 1.1 * radius / np.sin(half)
    direction = direction / np.linalg.norm(direction)
    return centre, centre + direction * distance


def holds_hand(points: NDArray[np.float64], camera: Any) -> bool:
    """Whether every corner of the hand's bounds is in a tab's view (with a margin)."""
    import viser.transforms as tf

    lo, hi = hand_box(points)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])  # fmt: skip
    local = (corners - np.asarray(camera.position)) @ tf.SO3(camera.wxyz).as_matrix()
    if (local[:, 2] <= 0).any():
        return False
    half_y = np.tan(camera.fov / 2) * 0.95
    half_x = np.tan(camera.fov / 2) * camera.image_width / camera.image_height * PANEL_FREE
    return bool((np.abs(local[:, 0] / local[:, 2]) < half_x).all()
                and (np.abs(local[:, 1] / local[:, 2]) < half_y).all())  # fmt: skip


def reframe(points: NDArray[np.float64], client: Any) -> None:
    """Frame a tab's camera on the whole hand anew, from the side it looks from, unless its
    view holds the hand already (or the tab has not said how big its view is yet)."""
    seen = client.camera
    if seen.image_height <= 0 or holds_hand(points, seen):
        return
    direction = np.asarray(seen.position) - np.asarray(seen.look_at)
    look_at, position = framing(points, direction, float(seen.fov),
                                seen.image_width / seen.image_height)  # fmt: skip
    with client.atomic():  # the position moves the look-at point with it: first
        seen.position = tuple(position)
        seen.look_at = tuple(look_at)
