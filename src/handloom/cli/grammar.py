"""The ``handloom`` command line: a thin shell over the library."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table
from rich.text import Text

from handloom.cli.app import DesignArg, JsonOpt, app, fail, out
from handloom.cli.design_io import load, loaded_sensors, loaded_shapes, save
from handloom.design_file import (
    SensorsRecord,
    ShapeRecord,
    format_record,
    record_from_design,
)
from handloom.errors import HandloomError
from handloom.files import write_text_atomic
from handloom.grammar.derivation import (
    Application,
    derive,
)
from handloom.grammar.design import Design, Step, empty_design, with_locks
from handloom.grammar.design_space import count_design_space, finger_table
from handloom.grammar.graph_svg import render_svg
from handloom.grammar.palm_grid import Side
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import REFERENCE_GRAMMAR, load_grammar
from handloom.grammar.summary import change_summary, palm_map, summarize
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.fitting_steps import (
    StepCollides,
    apply_fitting_step,
    collision_of,
    fitting_steps,
)

MAX_COUNT_GRID = 3
MAX_COUNT_SEGMENTS = 8  # eight segments already give hands of over 5,000 digits


def _write(path: Path, text: str) -> None:
    try:
        write_text_atomic(path, text)
    except OSError as error:
        fail(f"{path}: cannot write the file: {error.strerror}")


def _grouped(applications: list[Application]) -> list[tuple[str, str, str, str]]:
    """One row per rule and target: the option values that apply, merged."""
    rows: dict[tuple[str, str], tuple[dict[str, list[str]], str]] = {}
    for a in applications:
        options, _ = rows.setdefault((a.step.rule, a.step.at), ({}, a.description))
        for name, value in a.step.options().items():
            if str(value) not in options.setdefault(name, []):
                options[name].append(str(value))
    result = []
    for (rule, at), (options, description) in rows.items():
        if "side" in options:
            description = description.split(":")[0]
        text = " ".join(f"--{k} {'|'.join(v)}" for k, v in options.items())
        result.append((rule, at, text, description))
    return result


@app.command()
def example(
    name: Annotated[
        str | None, typer.Argument(help="egg, wing_screw, water_bottle or scissors.")
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Where to write it ('-': standard output)."),
    ] = None,
    rest: Annotated[
        bool,
        typer.Option("--rest", help="Leave out the paper's shape and sensors: the topology only."),
    ] = False,
) -> None:
    """Write one of the four hands of the paper as a design file, with the paper's shape."""
    if name is None:
        for hand in PAPER_HANDS.values():
            out().print(f"{hand.name:14} {hand.title}")
        return
    found = PAPER_HANDS.get(name.replace("-", "_"))
    if found is None:
        fail(f"no example '{name}'; the examples are {', '.join(PAPER_HANDS)}")
    hand = found
    design = hand.design()
    shape = None if rest else _paper_shape_record(hand.name, design)
    sensors = None if rest else _paper_sensors_record(hand.name, design, shape)
    if str(output) == "-":
        sys.stdout.write(format_record(record_from_design(design, shape=shape, sensors=sensors)))
        return
    path = output or Path(f"{hand.name}.json")
    loaded_shapes[path] = shape
    loaded_sensors[path] = sensors
    save(path, design, REFERENCE_GRAMMAR)
    out().print(f"wrote {path}: {hand.title} ({len(design.steps)} rule applications)")


def _paper_sensors_record(
    name: str, design: Design, shape: ShapeRecord | None
) -> SensorsRecord | None:
    from handloom.paper.sensors import paper_sensors_record

    return paper_sensors_record(name, design, shape)


def _paper_shape_record(name: str, design: Design) -> ShapeRecord | None:
    from handloom.paper.shapes import paper_shape_record

    return paper_shape_record(name, design)


@app.command()
def new(
    path: DesignArg,
    grammar: Annotated[
        str, typer.Option(help="'reference' or the path of a grammar file (TOML).")
    ] = REFERENCE_GRAMMAR,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
) -> None:
    """Start an empty design: the wrist (W) alone."""
    if path.exists() and not force:
        fail(f"{path} exists; pass --force to overwrite it")
    try:
        loaded = load_grammar(grammar)
    except HandloomError as error:
        fail(str(error))
    reference = grammar
    if grammar != REFERENCE_GRAMMAR:  # the design file finds its grammar from its own folder
        reference = os.path.relpath(Path(grammar).resolve(), path.resolve().parent)
    save(path, empty_design(loaded), reference)
    out().print(f"wrote {path}: an empty design; next: handloom rules {path}")


@app.command()
def rules(path: DesignArg, as_json: JsonOpt = False) -> None:
    """List the rules that can be applied to a design, with their targets and options."""
    design, _ = load(path)
    applications = fitting_steps(design)
    if as_json:
        rows = [
            {
                "rule": a.step.rule,
                "at": a.step.at,
                **a.step.options(),
                "description": a.description,
            }
            for a in applications
        ]
        out().print_json(json.dumps(rows))
        return
    if design.complete:
        out().print(f"{path} is complete: no rule applies. Next: handloom show {path}")
        return
    if not applications:
        out().print(
            f"{path} is a dead end: no rule applies, yet {', '.join(design.open_symbols())} "
            "are open. Undo a step (handloom undo) and try another."
        )
        return
    table = Table(title=f"rules that apply to {path}", title_justify="left")
    for column in ("rule", "at", "options", "what it does"):
        table.add_column(column)
    for row in _grouped(applications):
        table.add_row(*row)
    out().print(table)
    out().print(f"apply one with: handloom apply {path} RULE --at NODE [options]")


@app.command()
def apply(
    path: DesignArg,
    rule: Annotated[str, typer.Argument(help="The rule id, e.g. Rp1.", show_default=False)],
    at: Annotated[
        str | None, typer.Option("--at", help="The target node (e.g. C1), or P for the palm.")
    ] = None,
    side: Annotated[Side | None, typer.Option(help="Palm rules: up, down, left or right.")] = None,
    turn: Annotated[
        int | None, typer.Option(help="Joint rules: 0, 90, 180 or 270 degrees.")
    ] = None,
    branches: Annotated[int | None, typer.Option(help="Fork rules: how many branches.")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Apply a rule to a design file, in place. A rule that does not apply changes nothing."""
    design, grammar_ref = load(path)
    rule = rule.strip()
    if rule not in design.grammar.rules:
        fail(f"{rule}: no such rule; the grammar has {', '.join(design.grammar.rules)}")
    if at is None:
        targets = sorted({a.step.at for a in fitting_steps(design) if a.step.rule == rule})
        if len(targets) != 1:
            hint = f": it applies at {', '.join(targets)}" if targets else ""
            fail(f"{rule}: say where with --at{hint}")
        at = targets[0]
    step = Step(rule=rule, at=at, side=side, turn=turn, branches=branches)
    try:
        updated, change = apply_fitting_step(design, step)
    except StepCollides as error:
        fail(f"{error}; the design is unchanged")
    except HandloomError as error:
        with contextlib.suppress(HandloomError):
            at = design.node(at).name  # "1" or "c1" as the design names it
        here = [a for a in fitting_steps(design) if a.step.at.lower() == at.lower()]
        hint = ""
        if here:
            hint = (
                "\n  what applies at "
                + at
                + ": "
                + ", ".join(sorted({f"{r} {o}".strip() for r, _, o, _ in _grouped(here)}))
            )
        fail(f"{error}{hint}")
    save(path, updated, grammar_ref)
    if as_json:
        sys.stdout.write(json.dumps(change_summary(updated, change), indent=2) + "\n")
        return
    names = [updated.nodes[i].name for i in change.added]
    parts = [f"applied {change.step.describe()}"]
    if names:
        parts.append("added " + ", ".join(names))
    relabelled = [f"{old}{i}→{new}{i}" for i, old, new in change.relabelled]
    if relabelled:
        parts.append("relabelled " + ", ".join(relabelled))
    if change.palm_closed:
        parts.append("closed the palm")
    out().print("; ".join(parts))
    if updated.complete:
        out().print(f"the design is complete. Next: handloom show {path}")


@app.command()
def undo(
    path: DesignArg,
    steps: Annotated[int, typer.Option(min=1, help="How many rule applications to take back.")] = 1,
) -> None:
    """Take back the last rule applications of a design file."""
    design, grammar_ref = load(path)
    if steps > len(design.steps):
        fail(f"{path} has {len(design.steps)} rule applications; cannot undo {steps}")
    kept = design.steps[: len(design.steps) - steps]
    previous = with_locks(derive(design.grammar, kept), design.locked)
    save(path, previous, grammar_ref)
    taken = ", ".join(s.describe() for s in design.steps[len(kept) :])
    out().print(f"undid {taken}")


@app.command()
def lock(
    path: DesignArg,
    node: Annotated[str, typer.Argument(help="The joint to lock, e.g. k1.", show_default=False)],
    unlock: Annotated[bool, typer.Option("--unlock", help="Drive the joint again.")] = False,
) -> None:
    """Lock a joint (no motor drives it) or unlock it."""
    design, grammar_ref = load(path)
    try:
        target = design.node(node)
    except HandloomError as error:
        fail(str(error))
    if design.grammar.component_of(target.symbol).joint is None:
        fail(
            f"{target.name} is not a joint; joints are {', '.join(j.node for j in design.joints())}"
        )
    locked = design.locked - {target.id} if unlock else design.locked | {target.id}
    changed = replace(design, locked=locked)
    if unlock:
        from handloom.parts.box_limits import too_many_servos

        beyond = too_many_servos(changed)
        if beyond is not None:
            fail(f"cannot drive {target.name} again: {beyond}")
    save(path, changed, grammar_ref)
    out().print(f"{target.name} is {'driven' if unlock else 'locked'}")


@app.command()
def show(path: DesignArg, as_json: JsonOpt = False) -> None:
    """Summarize a design: completeness, canonical key, parts, fingertips, joints."""
    design, _ = load(path)
    summary = summarize(design)
    if as_json:
        sys.stdout.write(json.dumps(summary, indent=2) + "\n")
        return
    state = ("complete", "green") if summary["complete"] else "open: " + ", ".join(summary["open"])
    out().print(
        Text.assemble((str(path), "bold"), "  ", state, f"  ({summary['steps']} rule applications)")
    )
    out().print("parts    " + "  ".join(f"{s}×{n}" for s, n in summary["counts"].items()))
    out().print(f"fingers  {summary['fingers']} fingertip(s)")
    if summary["joints"]:
        out().print("joints")
        for joint in summary["joints"]:
            driven = "driven" if joint["driven"] else "locked"
            if joint["caps_only"]:
                driven = "fixed: it carries only a cap, so it is built fused and has no motor"
            out().print(f"  {joint['node']:6} {joint['type']:18} {driven}")
    out().print("palm (distal side up)")
    for line in palm_map(design):
        out().print("  " + line)
    out().print(f"key      {summary['key']}", soft_wrap=True)


@app.command()
def graph(
    path: DesignArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="The SVG file to write.")],
) -> None:
    """Draw the design graph as SVG: non-terminals green, terminals yellow, palm on its grid."""
    design, _ = load(path)
    _write(output, render_svg(design, title=path.stem))
    out().print(f"wrote {output}")


def _scientific(number: int) -> str:
    """A count briefly: in full below a million, else as 1.57e+23 (exact for any size)."""
    if number < 10**6:
        return str(number)
    digits = str(number)
    exponent = len(digits) - 1
    leading = (int(digits[:4]) + 5) // 10  # three significant digits, rounded
    if leading == 1000:
        leading, exponent = 100, exponent + 1
    return f"{leading // 100}.{leading % 100:02d}e+{exponent:02d}"


@app.command()
def count(
    grid: Annotated[
        int, typer.Option(min=1, max=MAX_COUNT_GRID, help="Palm window: g × g cells.")
    ] = 3,
    fingers: Annotated[int, typer.Option(min=0, help="At most this many fingers.")] = 6,
    segments: Annotated[
        int,
        typer.Option(min=1, max=MAX_COUNT_SEGMENTS, help="At most this many segments a finger."),
    ] = 3,
    as_json: JsonOpt = False,
) -> None:
    """Count the design space exactly: distinct fingers, palms and hands (docs/design-space.md)."""
    sys.set_int_max_str_digits(0)  # the exact counts are printed in full, however long
    grammar = load_grammar(REFERENCE_GRAMMAR)
    result = count_design_space(grammar, grid=grid, max_fingers=fingers, max_segments=segments)
    table = finger_table(grammar, segments)
    if as_json:
        payload = {
            "grid": grid,
            "max_fingers": fingers,
            "max_segments": segments,
            "fingers": str(result.fingers),
            "fingers_by_segments": {str(n): str(c) for n, c in table},
            "palms": result.palms,
            "palms_by_knuckles": {str(k): v for k, v in result.palms_by_knuckles.items()},
            "hands": str(result.hands),
            "paper": {
                "fingers": "about 10^8 (3 segments)",
                "hands": "at least 10^49 (3 x 3, 6 fingers)",
            },
        }
        sys.stdout.write(json.dumps(payload, indent=2) + "\n")
        return
    out().print("distinct fingers by segments (the paper: about 10^8 for three segments)")
    for n, c in table:
        out().print(f"  {n:2}  {_scientific(c)}" + (f"  ({c})" if 10**6 <= c < 10**40 else ""))
    out().print(f"distinct complete palms in a {grid} × {grid} window: {result.palms}")
    out().print(
        f"distinct hands, {grid} × {grid} palm, at most {fingers} fingers of at most "
        f"{segments} segments: {_scientific(result.hands)}  (the paper: at least 10^49)"
    )
    out().print(f"  exactly {result.hands}", soft_wrap=True)


@app.command("random")
def random_(
    output: Annotated[Path, typer.Option("-o", "--output", help="The design file to write.")],
    seed: Annotated[int, typer.Option(help="The same seed gives the same design.")] = 0,
    size: Annotated[
        int, typer.Option(min=2, help="About how many parts before it closes up.")
    ] = 24,
    sensors: Annotated[
        bool,
        typer.Option(
            "--sensors",
            help="Also cover every finger, first part to tip, with a sensor cover and a grid of "
            "palmar sensing points (as `handloom sensors ... cover/select` would).",
        ),
    ] = False,
    sensor_grid: Annotated[
        str,
        typer.Option(
            help="--sensors: rows x columns of sensing points a finger (smaller where a "
            "finger or the read-out cannot hold it)."
        ),
    ] = "3x2",
) -> None:
    """Write a random complete design whose parts do not collide."""
    grid = _sensor_grid(sensor_grid) if sensors else None
    design = random_design(
        load_grammar(REFERENCE_GRAMMAR),
        seed,
        size=size,
        veto=collision_of,
    )
    covers = ""
    if grid is None:
        save(output, design, REFERENCE_GRAMMAR)
    else:
        from handloom.design_file import save_design
        from handloom.knit.finger_covers import cover_every_finger
        from handloom.parts.assembly import assemble

        try:
            record = cover_every_finger(assemble(design), None, grid)
        except HandloomError as error:
            fail(f"seed {seed}: {error}")
        try:
            save_design(output, design, REFERENCE_GRAMMAR, None, record)
        except OSError as error:
            fail(f"{output}: cannot write the design file: {error.strerror}")
        points = sum(len(c.sensing) for c in record.covers)
        covers = f", {len(record.covers)} sensor cover(s) with {points} sensing points"
    out().print(
        f"wrote {output}: {len(design.nodes)} parts, {len(design.fingertips())} fingertip(s)"
        + covers
    )


def _sensor_grid(text: str) -> tuple[int, int]:
    parts = text.lower().replace(" ", "").split("x")
    if len(parts) != 2 or not all(p.isdigit() and 1 <= int(p) <= 32 for p in parts):
        fail(f"--sensor-grid must be rows x columns, 1 to 32 each, like 3x2, not {text!r}")
    return int(parts[0]), int(parts[1])
