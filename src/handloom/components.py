"""Which model a symbol has: a user component's, or a built-in one."""

from __future__ import annotations

from handloom.component_library import builtin_model
from handloom.component_model import ComponentModel
from handloom.errors import HandloomError
from handloom.grammar import Grammar


class UnknownComponentModel(HandloomError):
    """A grammar names a component with no geometry."""


def model_for(grammar: Grammar, symbol: str, branches: int | None, locked: bool) -> ComponentModel:
    component = grammar.component_id(symbol)
    model = builtin_model(component, branches, locked)
    if model is None:
        raise UnknownComponentModel(
            f"component '{component}' (symbol {symbol}) has no geometry: give it a model file "
            "(see docs/components.md, 'Your own component')"
        )
    return model
