"""Which model a symbol has: a user component's (its grammar names a model file), or a built-in."""

from __future__ import annotations

from pathlib import Path

from handloom.errors import HandloomError
from handloom.grammar.rules import REFERENCE_GRAMMAR, Grammar
from handloom.parts.component_library import builtin_model
from handloom.parts.component_model import ComponentModel


class UnknownComponentModel(HandloomError):
    """A grammar names a component with no geometry."""


def model_for(grammar: Grammar, symbol: str, branches: int | None, locked: bool) -> ComponentModel:
    component = grammar.component_id(symbol)
    spec = grammar.component_of(symbol)
    if spec.model is not None:
        from handloom.parts.user_components import load_user_component

        base = Path(".") if grammar.source == REFERENCE_GRAMMAR else Path(grammar.source).parent
        return load_user_component(base / spec.model, component, spec, locked)
    model = builtin_model(component, branches, locked)
    if model is None:
        raise UnknownComponentModel(
            f"component '{component}' (symbol {symbol}) has no geometry: give it a model file "
            '(model = "my_part.toml" in the grammar; see docs/components.md)'
        )
    return model
