"""The docs tell the truth: the tutorial's commands give the outputs and pictures it shows.

Run with HANDLOOM_UPDATE_DOCS=1 (``make docs``) to rewrite the pictures under docs/images.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from conftest import ROOT
from handloom.cli import app
from handloom.grammar.graph_svg import render_svg
from handloom.paper.hands import PAPER_HANDS

DOCS = ROOT / "docs"
IMAGES = DOCS / "images"
UPDATE = os.environ.get("HANDLOOM_UPDATE_DOCS") == "1"


def console_sessions(markdown: str) -> list[tuple[str, str]]:
    """(command, expected output) for every ``$ handloom`` line of the console blocks."""
    sessions: list[tuple[str, str]] = []
    for block in re.findall(r"```console\n(.*?)```", markdown, flags=re.S):
        for chunk in re.split(r"^\$ ", block, flags=re.M)[1:]:
            command, _, output = chunk.partition("\n")
            sessions.append((command, output))
    return sessions


def _check_rendered(made: Path) -> None:
    """A rendered PNG matches the shipped one within a small mean difference (renderers vary
    a little between machines); with HANDLOOM_UPDATE_DOCS=1 it replaces it."""
    import numpy as np
    from PIL import Image

    if UPDATE:
        shutil.copyfile(made, IMAGES / made.name)
    shipped = np.asarray(Image.open(IMAGES / made.name).convert("RGB"), dtype=float)
    fresh = np.asarray(Image.open(made).convert("RGB"), dtype=float)
    assert shipped.shape == fresh.shape
    assert np.abs(shipped - fresh).mean() < 1.0, f"docs/images/{made.name} is stale: make docs"


def _check_pictures(produced: Path, names: list[str]) -> None:
    for name in names:
        made = produced / name
        if UPDATE:
            IMAGES.mkdir(exist_ok=True)
            shutil.copyfile(made, IMAGES / name)
        assert made.read_bytes() == (IMAGES / name).read_bytes(), f"docs/images/{name} is stale"


def test_the_tutorial_runs_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "images").mkdir()
    sessions = console_sessions((DOCS / "tutorial.md").read_text())
    assert len(sessions) > 10
    runner = CliRunner()
    for command, expected in sessions:
        words = shlex.split(command)
        assert words[0] == "handloom"
        result = runner.invoke(app, words[1:], env={"COLUMNS": "100"}, catch_exceptions=False)
        wanted_code = 1 if expected.startswith("error:") else 0
        assert result.exit_code == wanted_code, f"$ {command}\n{result.output}"
        assert result.output.rstrip() == expected.rstrip(), f"$ {command}"
    pictures = sorted(re.findall(r"\]\(images/([\w-]+\.svg)\)", (DOCS / "tutorial.md").read_text()))
    assert pictures == ["first-hand.svg", "first-palm.svg"]
    _check_pictures(tmp_path / "images", pictures)


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_paper_hand_pictures_are_what_handloom_graph_draws(tmp_path, name):
    runner = CliRunner()
    picture = tmp_path / f"{name}.svg"
    result = runner.invoke(
        app, ["graph", str(ROOT / "examples" / f"{name}.json"), "-o", str(picture)]
    )
    assert result.exit_code == 0, result.output
    assert picture.read_text() == render_svg(PAPER_HANDS[name].design(), title=name)
    _check_pictures(tmp_path, [picture.name])


def test_the_readme_python_example_runs(capsys):
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    assert "W(up:C)" in capsys.readouterr().out


def test_readme_opens_with_the_two_commands():
    readme = (ROOT / "README.md").read_text()
    first_block = re.search(r"```(?:sh|console)?\n(.*?)```", readme, flags=re.S)
    assert first_block is not None
    commands = [line.split("#")[0].strip() for line in first_block.group(1).splitlines()]
    assert [c for c in commands if c] == ["make demo", "make test"]
    assert readme.index("make demo") < 600


# A second view where the default one hides what the paper's shape does (docs/paper-hands.md):
# the egg's lower fork from above its palm side, the wing screw's offset from above, the bottle's
# curved fingers seen along the upper finger, from the wrist.
SHAPE_VIEWS = {
    "egg": ("palm", (70.0, -100.0)),
    "wing_screw": ("top", (90.0, -90.0)),
    "water_bottle": ("front", (0.0, -90.0)),
}


def _render_shaped(name: str, made: Path, view: tuple[float, float] | None = None) -> None:
    from handloom.make.hand_model import hand_meshes
    from handloom.make.render import render_png
    from handloom.paper.shapes import paper_shape
    from handloom.parts.assembly import assemble
    from handloom.parts.print_parts import print_parts
    from handloom.shape.deformed_parts import deform_parts

    design = PAPER_HANDS[name].design()
    assembly = assemble(design)
    shaped, _ = deform_parts(assembly, print_parts(assembly), paper_shape(name, design))
    meshes = [(m, c) for _, m, c in hand_meshes(assembly, shaped)]
    if view is None:
        render_png(meshes, made, size=(720, 520))
    else:
        render_png(meshes, made, view=view, size=(720, 520))


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_paper_hand_build_pictures_are_what_the_build_renders(tmp_path, name):
    """The paper's hands, shaped as in the paper, built into parts."""
    made = tmp_path / f"{name}-built.png"
    _render_shaped(name, made)
    _check_rendered(made)


@pytest.mark.parametrize("name", list(SHAPE_VIEWS))
def test_paper_shape_views_are_what_the_build_renders(tmp_path, name):
    label, view = SHAPE_VIEWS[name]
    made = tmp_path / f"{name}-{label}.png"
    _render_shaped(name, made, view)
    _check_rendered(made)


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_cover_pattern_pictures_are_what_the_build_draws(tmp_path, name):
    """docs/knitting.md shows each paper hand's first sensor cover, flat."""

    from handloom.design_file import load_design
    from handloom.knit.pattern_png import pattern_png
    from handloom.knit.programs import knit_covers
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record

    design, record = load_design(ROOT / "examples" / f"{name}.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, name)
    first = knit_covers(assembly, shape, record.sensors)[0]
    made = tmp_path / f"{name}-cover.png"
    pattern_png(first, made)
    _check_rendered(made)


def test_every_picture_the_docs_show_is_shipped():
    pages = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]
    for page in pages:
        for link in re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", page.read_text()):
            assert (page.parent / link).exists(), f"{page.name} shows {link}, which is missing"


def test_the_motor_box_picture_is_what_the_build_renders(tmp_path):
    """docs/motor-box.md shows the egg's box from above, with its hand."""
    from handloom.make.hand_model import hand_meshes
    from handloom.make.motor_box import box_meshes, motor_box
    from handloom.make.render import render_png
    from handloom.parts.assembly import assemble
    from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
    from handloom.parts.motor_specs import DEFAULT_FLANGE, flange_named
    from handloom.parts.print_parts import print_parts

    assembly = assemble(PAPER_HANDS["egg"].design())
    parts = print_parts(assembly)
    box = motor_box(assembly, parts, flange_named(DEFAULT_FLANGE), PRINTERS[DEFAULT_PRINTER])
    meshes = [(m, c) for _, m, c in [*hand_meshes(assembly, parts), *box_meshes(box)]]
    made = tmp_path / "motor-box.png"
    render_png(meshes, made, view=(60.0, -90.0), size=(720, 560))
    _check_rendered(made)
