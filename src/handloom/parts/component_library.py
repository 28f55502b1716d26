"""The 13 built-in components: cages, ports, knitting cells, print pieces and kinematics.

Each builder returns a :class:`ComponentModel` in the component's own frame; sizes come from
``dimensions.py``. Upper- and lower-case symbols share a model (a non-terminal renders as the part
it will become), so a partial design can be shown.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

from handloom.parts.component_model import (
    ComponentModel,
)
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.finger_components import finger_fork, finger_joint, shaft
from handloom.parts.palm_components import knuckle, palm_cell

# -- the table -----------------------------------------------------------------------------------


@cache
def builtin_model(
    component: str, branches: int | None = None, locked: bool = False
) -> ComponentModel | None:
    """The model of a built-in component, or None if ``component`` is not one."""
    builders: dict[str, Callable[[], ComponentModel]] = {
        "wrist": lambda: palm_cell("wrist", mount=True),
        "palm_connector": lambda: palm_cell("palm_connector", mount=False),
        "adduction_knuckle": lambda: knuckle("adduction_knuckle", adduction=True, locked=locked),
        "no_adduction_knuckle": lambda: knuckle(
            "no_adduction_knuckle", adduction=False, locked=False
        ),
        "finger_body": lambda: shaft("finger_body", D.body_length),
        "finger_fork": lambda: finger_fork(branches or 2),
        "finger_joint": lambda: finger_joint(locked),
        "finger_phalanx": lambda: shaft("finger_phalanx", D.phalanx_length),
        "empty": lambda: shaft("empty", D.empty_length, tip="square"),
        "square_fingertip": lambda: shaft("square_fingertip", D.square_tip_length, tip="square"),
        "solid_finger": lambda: shaft("solid_finger", D.solid_length),
        "finger_adapter": lambda: shaft("finger_adapter", D.adapter_length),
        "rounded_fingertip": lambda: shaft("rounded_fingertip", D.tip_length, tip="round"),
    }
    build = builders.get(component)
    return build() if build else None
