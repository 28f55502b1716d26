"""The package layout is the pipeline: every import points down it, and no import circles.

The checker reads every module's imports from its source (function-level and ``TYPE_CHECKING``
imports too: a circle hidden inside a function is still a circle), so it needs nothing imported.
"""

from __future__ import annotations

import ast
import itertools
import os
import re
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "handloom"
# The stages in pipeline order: a module may import from its own stage and from earlier ones.
# ``errors``, ``files`` and ``discrete`` (rounding) are below everything; the design file sits
# on the grammar, since a file is a grammar reference and a derivation; the package root is the
# public API over all.
STAGES: tuple[tuple[str, ...], ...] = (
    ("errors", "files", "discrete"),
    ("grammar",),
    ("design_file",),
    ("parts",),
    ("shape",),
    ("knit",),
    ("make",),
    ("sim",),
    ("tasks",),
    ("paper",),
    ("studio",),
    ("cli",),
)


def module_name(root: Path, path: Path) -> str:
    parts = [root.name, *path.relative_to(root).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(root: Path) -> dict[str, Path]:
    return {module_name(root, path): path for path in sorted(root.rglob("*.py"))}


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's own modules that ``name`` (at ``path``) imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)  # a submodule import
    return {module for module in found if module in known and module != name}


def import_graph(root: Path) -> nx.DiGraph:
    found = modules(root)
    graph = nx.DiGraph()
    for name, path in found.items():
        graph.add_node(name)
        for target in imports_of(name, path, set(found)):
            graph.add_edge(name, target)
    return graph


def stage_of(module: str, stages: tuple[tuple[str, ...], ...] = STAGES) -> int | None:
    """The rank of a module's stage; None for the package root (the public API)."""
    parts = module.split(".")
    if len(parts) == 1:
        return None
    for rank, names in enumerate(stages):
        if parts[1] in names:
            return rank
    raise AssertionError(f"{module} belongs to no stage: add its package to STAGES in {__file__}")


def layering_problems(root: Path, stages: tuple[tuple[str, ...], ...] = STAGES) -> list[str]:
    graph = import_graph(root)
    problems = []
    for cycle in sorted(nx.simple_cycles(graph)):
        first = cycle.index(min(cycle))  # each circle named from its first module, once
        cycle = cycle[first:] + cycle[:first]
        problems.append(f"import circle: {' → '.join([*cycle, cycle[0]])}")
    for source, target in sorted(graph.edges):
        here, there = stage_of(source, stages), stage_of(target, stages)
        if there is None:
            problems.append(f"{source} imports the package root (the public API): import the "
                            "module that defines the name instead")  # fmt: skip
        elif here is not None and there > here:
            problems.append(f"{source} imports {target}, from a later stage of the pipeline")
    return problems


def test_every_import_points_down_the_pipeline_and_none_makes_a_circle():
    problems = layering_problems(PACKAGE)
    assert not problems, "\n".join(problems)


def test_every_module_belongs_to_a_stage():
    for module in modules(PACKAGE):
        stage_of(module)  # raises for a module outside every stage


def test_the_checker_finds_a_circle_and_a_backward_import(tmp_path):
    """The layering test can fail: a copy of a tiny pipeline with both faults is caught."""
    root = tmp_path / "pipeline"
    for package in ("early", "late"):
        (root / package).mkdir(parents=True)
        (root / package / "__init__.py").write_text('"""A stage."""\n')
    (root / "__init__.py").write_text("")
    (root / "early" / "a.py").write_text("from pipeline.early.b import B\n\nA = 1\n")
    (root / "early" / "b.py").write_text("def f():\n    from .a import A  # a hidden circle\n")
    (root / "early" / "c.py").write_text("from pipeline.late import d\n")
    (root / "late" / "d.py").write_text("from pipeline.early import c\n")
    problems = layering_problems(root, (("early",), ("late",)))
    assert "import circle: pipeline.early.a → pipeline.early.b → pipeline.early.a" in problems
    assert "pipeline.early.c imports pipeline.late.d, from a later stage of the pipeline" in (
        problems
    )
    one_stage = layering_problems(root, (("early", "late"),))
    assert len(one_stage) == 2 and all(p.startswith("import circle") for p in one_stage)


@pytest.mark.parametrize("module", sorted(m for m in modules(PACKAGE) if m.count(".") == 1
                                          and (PACKAGE / m.split(".")[1]).is_dir()))  # fmt: skip
def test_each_stage_says_what_it_takes_what_it_gives_and_where_to_start(module):
    init = PACKAGE / module.split(".")[1] / "__init__.py"
    doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
    assert re.search(r"\bTakes:", doc), f"{init}: say what the stage takes"
    assert re.search(r"\bGives:", doc), f"{init}: say what the stage gives"
    start = re.search(r"Open ``(\w+)`` first", doc)
    assert start, f"{init}: name the module a reader opens first (Open ``name`` first)"
    assert (init.parent / f"{start.group(1)}.py").exists(), f"{init}: {start.group(1)}.py"


def test_no_module_is_over_500_lines():
    long = {
        name: n
        for name, path in modules(PACKAGE).items()
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > 500
    }
    assert long == {}


def test_the_architecture_page_lists_the_stages_in_pipeline_order():
    page = (PACKAGE.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    listed = re.findall(r"^\| `(\w+)/?` \|", page, re.M)
    expected = [name for names in STAGES for name in names]
    assert listed == expected


def test_the_architecture_picture_is_drawn_from_the_code():
    """docs/images/architecture.svg shows the stages' real imports; ``make docs`` redraws it."""
    from architecture_picture import PIPELINE, architecture_svg, stage_edges

    graph = import_graph(PACKAGE)
    edges = stage_edges(graph)
    line = [stage for stage, _, _ in PIPELINE]
    for before, after in itertools.pairwise(line):  # each arrow is a real dependency
        assert {(after, before), (before, after)} & edges, f"{before} and {after} share no import"
    picture = PACKAGE.parents[1] / "docs" / "images" / "architecture.svg"
    drawn = architecture_svg(graph)
    if os.environ.get("HANDLOOM_UPDATE_DOCS") == "1":
        picture.write_text(drawn, encoding="utf-8")
    assert picture.read_text(encoding="utf-8") == drawn, "docs/images/architecture.svg: make docs"
