"""The grammar as data: load a grammar file, check it, and index it for the derivation engine.

A grammar file is TOML (see ``reference_grammar.toml`` beside this module and docs/grammar.md).
Loading rejects unknown keys, unknown symbols and inconsistent rules with a message that names
the file, the rule and the field.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from handloom.errors import GrammarError
from handloom.files import read_text
from handloom.grammar.palm_grid import SIDES, Side, is_side

REFERENCE_GRAMMAR = "reference"
PORT_SIDE = "side"
PORT_NEXT_FREE = "next_free"
BRANCH_PREFIX = "branch"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PortSpec(_Strict):
    name: str
    kind: str
    facing: Side | Literal["outward"] | None = None
    keep_clear: bool = False


class ComponentSpec(_Strict):
    name: str
    layer: Literal["palm", "finger"]
    ports: tuple[PortSpec, ...] = ()
    branch_ports: bool = False
    cap: bool = False
    joint: Literal["pin", "knuckle adduction"] | None = None
    # A user component's geometry: a spec file (TOML) beside the grammar; see docs/components.md.
    model: str | None = None


class SymbolSpec(_Strict):
    component: str


class OptionSpec(_Strict):
    values: tuple[str, ...] | tuple[int, ...]
    default: str | int | None = None
    help: str = ""


class PalmSpec(_Strict):
    symbol: str
    closed: str
    counts: str
    forms_without: tuple[str, ...] = ()
    on_form: dict[str, str] = {}


class RuleSpec(_Strict):
    id: str
    grammar: Literal["palm", "finger"]
    lhs: str
    becomes: str | None = None
    attach: tuple[str, ...] = ()
    port: str | None = None
    options: tuple[Literal["side", "turn", "branches"], ...] = ()
    when: Literal["k+", "k0"] | None = None
    description: str


class GrammarSpec(_Strict):
    schema_: Literal[1] = Field(alias="schema")
    name: str
    start: str
    options: dict[str, OptionSpec]
    components: dict[str, ComponentSpec]
    symbols: dict[str, SymbolSpec]
    palm: PalmSpec
    rules: tuple[RuleSpec, ...]

    model_config = ConfigDict(extra="forbid", frozen=True)


def is_terminal(symbol: str) -> bool:
    """The paper's convention: lower case is a terminal, upper case a non-terminal."""
    return symbol[:1].islower()


@dataclass(frozen=True)
class Grammar:
    """A checked grammar, indexed for the engine. Build it with :func:`load_grammar`."""

    spec: GrammarSpec
    source: str  # the file it came from, or "reference"
    rules: dict[str, RuleSpec] = field(init=False)
    rules_by_lhs: dict[str, tuple[RuleSpec, ...]] = field(init=False)
    # each part's ports as asked for, kept: the engine asks millions of times when it
    # enumerates designs, and the spec is frozen
    _ports: dict[tuple[str, int | None], tuple[str, ...]] = field(
        init=False, default_factory=dict, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        by_id = {rule.id: rule for rule in self.spec.rules}
        by_lhs: dict[str, list[RuleSpec]] = {}
        for rule in self.spec.rules:
            by_lhs.setdefault(rule.lhs, []).append(rule)
        object.__setattr__(self, "rules", by_id)
        object.__setattr__(self, "rules_by_lhs", {k: tuple(v) for k, v in by_lhs.items()})

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def palm(self) -> PalmSpec:
        return self.spec.palm

    def component_of(self, symbol: str) -> ComponentSpec:
        return self.spec.components[self.spec.symbols[symbol].component]

    def component_id(self, symbol: str) -> str:
        return self.spec.symbols[symbol].component

    def ports_of(self, symbol: str, branches: int | None) -> tuple[str, ...]:
        """The attachable port names of a part, in order (fork branches by index)."""
        known = self._ports.get((symbol, branches))
        if known is not None:
            return known
        component = self.component_of(symbol)
        if component.branch_ports:
            ports = tuple(f"{BRANCH_PREFIX}{i}" for i in range(branches or 0))
        else:
            ports = tuple(p.name for p in component.ports if p.kind != "mount")
        self._ports[(symbol, branches)] = ports
        return ports

    def port_spec(self, symbol: str, port: str) -> PortSpec | None:
        for spec in self.component_of(symbol).ports:
            if spec.name == port:
                return spec
        return None

    def option_values(self, option: str) -> tuple[str | int, ...]:
        return self.spec.options[option].values

    def option_default(self, option: str) -> str | int | None:
        return self.spec.options[option].default


def _locate(raw: dict[str, Any], loc: tuple[int | str, ...]) -> str:
    """A readable path for a pydantic error location, naming the rule by its id."""
    parts: list[str] = []
    node: Any = raw
    for key in loc:
        if isinstance(key, int):
            parts[-1] += f"[{key}]"
            if isinstance(node, list) and 0 <= key < len(node):
                node = node[key]
                if isinstance(node, dict) and "id" in node and parts[-1].startswith("rules["):
                    parts[-1] += f" ({node['id']})"
            continue
        parts.append(str(key))
        node = node.get(key) if isinstance(node, dict) else None
    return ".".join(parts) if parts else "(top level)"


def _check(spec: GrammarSpec) -> list[str]:
    """Cross-field checks pydantic cannot express. Returns the problems found."""
    problems: list[str] = []
    symbols = spec.symbols
    palm = spec.palm
    for cid, component in spec.components.items():
        for port in component.ports:
            if not port.name.isidentifier() or port.name.startswith(BRANCH_PREFIX):
                problems.append(
                    f"components.{cid}.ports.{port.name}: a port name is an identifier "
                    f"not starting with '{BRANCH_PREFIX}'"
                )
    for name, symbol in symbols.items():
        if not (name.isascii() and name.isalpha()):
            problems.append(f"symbols.{name}: a symbol is made of the letters A-Z, a-z")
        if symbol.component not in spec.components:
            problems.append(f"symbols.{name}.component: unknown component '{symbol.component}'")
    for cid, component in spec.components.items():
        for port in component.ports:
            if component.layer == "palm" and port.facing is None and not is_side(port.name):
                problems.append(
                    f"components.{cid}.ports.{port.name}.facing: a palm part's port is named after "
                    f"a side ({', '.join(SIDES)}) or says which way it faces"
                )
        if component.branch_ports and component.ports:
            problems.append(f"components.{cid}: branch_ports and ports exclude each other")
    if problems:  # the checks below look symbols and components up
        return problems
    for field_name, value in (("symbol", palm.symbol), ("closed", palm.closed)):
        if value in symbols:
            problems.append(f"palm.{field_name}: '{value}' is already a component symbol")
    if is_terminal(palm.symbol) or not is_terminal(palm.closed):
        problems.append("palm: symbol must be upper case (non-terminal), closed lower case")
    for name in (*palm.forms_without, *palm.on_form, *palm.on_form.values()):
        if name not in symbols:
            problems.append(f"palm: unknown symbol '{name}'")
    if spec.start not in symbols or is_terminal(spec.start):
        problems.append(f"start: '{spec.start}' must be a non-terminal component symbol")
    elif spec.components[symbols[spec.start].component].layer != "palm":
        problems.append(f"start: '{spec.start}' must be a palm part")
    for option, values in spec.options.items():
        if option not in ("side", "turn", "branches"):
            problems.append(f"options.{option}: unknown option (side, turn, branches)")
        if values.default is not None and values.default not in values.values:
            problems.append(
                f"options.{option}.default: {values.default!r} is not one of its values"
            )
    if "side" in spec.options and not set(spec.options["side"].values) <= set(SIDES):
        problems.append(f"options.side.values: sides are {', '.join(SIDES)}")
    if "turn" in spec.options and not all(
        isinstance(v, int) and 0 <= v < 360 for v in spec.options["turn"].values
    ):
        problems.append("options.turn.values: turns are whole degrees from 0 to 359")
    if "branches" in spec.options and not all(
        isinstance(v, int) and v >= 1 for v in spec.options["branches"].values
    ):
        problems.append("options.branches.values: branch counts are whole numbers of at least 1")
    seen: set[str] = set()
    for index, rule in enumerate(spec.rules):
        problems.extend(_check_rule(spec, rule, f"rules[{index}] ({rule.id})", seen))
        seen.add(rule.id)
    return problems


def _check_rule(spec: GrammarSpec, rule: RuleSpec, where: str, seen: set[str]) -> list[str]:
    problems: list[str] = []
    symbols, palm = spec.symbols, spec.palm
    if rule.id in seen:
        problems.append(f"{where}.id: duplicate rule id")
    on_palm = rule.lhs == palm.symbol
    if not on_palm and rule.lhs not in symbols:
        problems.append(f"{where}.lhs: unknown symbol '{rule.lhs}'")
        return problems
    if is_terminal(rule.lhs):
        problems.append(
            f"{where}.lhs: '{rule.lhs}' is a terminal; only non-terminals are rewritten"
        )
    if rule.becomes is not None:
        allowed = {palm.closed} if on_palm else set(symbols)
        if rule.becomes not in allowed:
            problems.append(f"{where}.becomes: unknown symbol '{rule.becomes}'")
            return problems
    for i, name in enumerate(rule.attach):
        if name not in symbols:
            problems.append(f"{where}.attach[{i}]: unknown symbol '{name}'")
    if problems:
        return problems
    for option in rule.options:
        if option not in spec.options:
            problems.append(f"{where}.options: '{option}' has no domain under [options]")
    if rule.attach and rule.port is None:
        problems.append(f"{where}.port: a rule that attaches parts says at which port")
    if not rule.attach and rule.port is not None:
        problems.append(f"{where}.port: a rule that attaches nothing has no port")
    if on_palm:
        if rule.attach and rule.port != palm.counts:
            problems.append(f"{where}.port: rules on the palm attach at its '{palm.counts}' ports")
        if rule.options:
            problems.append(f"{where}.options: rules on the palm take no options")
        return problems
    head = rule.becomes or rule.lhs
    head_component = spec.components[symbols[head].component]
    lhs_component = spec.components[symbols[rule.lhs].component]
    if head_component.layer != lhs_component.layer:
        problems.append(
            f"{where}.becomes: '{head}' is not a {lhs_component.layer} part like '{rule.lhs}'"
        )
    kept = {p.name for p in head_component.ports}
    lost = [p.name for p in lhs_component.ports if p.name not in kept]
    if lost or (lhs_component.branch_ports and not head_component.branch_ports):
        problems.append(
            f"{where}.becomes: '{head}' lacks ports '{rule.lhs}' may already use "
            f"({', '.join(lost) or 'its branches'})"
        )
    for i, name in enumerate(rule.attach):
        on_a_side = i == 0 and rule.port == PORT_SIDE
        is_palm_part = spec.components[symbols[name].component].layer == "palm"
        if is_palm_part and not on_a_side:
            problems.append(
                f"{where}.attach[{i}]: '{name}' is a palm part: it goes first, on a side "
                "(port = 'side')"
            )
        if on_a_side and not is_palm_part:
            problems.append(f"{where}.attach[0]: '{name}' is not a palm part to put on a side")
    if rule.port == PORT_SIDE:
        if "side" not in rule.options:
            problems.append(f"{where}.options: port 'side' needs the 'side' option")
        if not any(p.kind == "side" for p in head_component.ports):
            problems.append(f"{where}.port: '{head}' has no side ports")
    elif rule.port == PORT_NEXT_FREE:
        if not head_component.branch_ports:
            problems.append(f"{where}.port: 'next_free' needs a part with branch ports")
    elif rule.port is not None and rule.port not in {p.name for p in head_component.ports}:
        problems.append(f"{where}.port: '{head}' has no port '{rule.port}'")
    if "side" in rule.options and rule.port != PORT_SIDE:
        problems.append(f"{where}.options: the 'side' option goes with port = 'side'")
    for i, name in enumerate(rule.attach[:-1]):
        if not any(p.name == "distal" for p in spec.components[symbols[name].component].ports):
            problems.append(f"{where}.attach[{i}]: '{name}' has no distal port to chain on")
    forks = [s for s in (head, *rule.attach) if spec.components[symbols[s].component].branch_ports]
    if "branches" in rule.options and len(forks) != 1:
        problems.append(f"{where}.options: 'branches' needs exactly one forked part in the rule")
    if forks and "branches" not in rule.options and spec.options.get("branches") is None:
        problems.append(f"{where}: a fork needs the 'branches' option domain")
    return problems


def _extended(raw: dict[str, Any], source: str) -> dict[str, Any]:
    """A grammar with ``extends = "reference"`` adds to the reference grammar: its options,
    components and symbols are added (or replace those of the same name), its rules appended."""
    base_name = raw.pop("extends")
    if base_name != REFERENCE_GRAMMAR:
        raise GrammarError(f"{source}: extends: only '{REFERENCE_GRAMMAR}' can be extended")
    text = resources.files("handloom.grammar").joinpath("reference_grammar.toml").read_text("utf-8")
    merged = tomllib.loads(text)
    for table in ("options", "components", "symbols"):
        merged[table] = {**merged[table], **raw.pop(table, {})}
    merged["rules"] = [*merged["rules"], *raw.pop("rules", [])]
    merged.update(raw)  # name, start, palm: the user's own, if given
    return merged


def parse_grammar(text: str, source: str) -> Grammar:
    """Parse and check grammar TOML text; ``source`` names it in errors."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise GrammarError(f"{source}: not valid TOML: {error}") from error
    if "extends" in raw:
        raw = _extended(raw, source)
    try:
        spec = GrammarSpec.model_validate(raw)
    except ValidationError as error:
        lines = [f"{_locate(raw, tuple(e['loc']))}: {e['msg']}" for e in error.errors()]
        raise GrammarError(f"{source}: " + "; ".join(lines)) from None
    problems = _check(spec)
    if problems:
        raise GrammarError(f"{source}: " + "; ".join(problems))
    return Grammar(spec=spec, source=source)


def load_grammar(name_or_path: str | Path = REFERENCE_GRAMMAR) -> Grammar:
    """The shipped reference grammar by name, or a user grammar file by path."""
    if str(name_or_path) == REFERENCE_GRAMMAR:
        return reference_grammar()
    path = Path(name_or_path)
    text = read_text(path, "grammar file", GrammarError)
    return parse_grammar(text, str(path))


@cache
def reference_grammar() -> Grammar:
    text = resources.files("handloom.grammar").joinpath("reference_grammar.toml").read_text("utf-8")
    return parse_grammar(text, REFERENCE_GRAMMAR)
