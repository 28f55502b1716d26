"""The picture of docs/architecture.md, drawn from the package itself: the stages in pipeline
order, the data each hands to the next, and (thin, grey) every stage-to-stage import the code
really has, so the picture cannot drift from the code (``make docs`` redraws it)."""

from __future__ import annotations

from html import escape

import networkx as nx

# What each stage of the main line hands to the next (drawn on the arrow after it).
PIPELINE: tuple[tuple[str, str, str], ...] = (
    ("design_file", "the design file", "steps, shape, sensors"),
    ("grammar", "grammar/", "Design (graph)"),
    ("parts", "parts/", "Assembly, parts"),
    ("shape", "shape/", "Shape, deformed parts"),
    ("knit", "knit/", "covers, programs, map"),
    ("make", "make/", "BuildResult"),
    ("sim", "sim/", "MJCF, SimHand"),
    ("tasks", "tasks/", ""),
)
SHELLS = ("studio", "cli")
BOX_W, BOX_H, GAP, LEFT, TOP = 104, 44, 40, 20, 150


def stage_edges(graph: nx.DiGraph) -> set[tuple[str, str]]:
    """(importer, imported) between the top-level stages of the module graph."""
    edges = set()
    for source, target in graph.edges:
        a, b = source.split(".")[1:2], target.split(".")[1:2]
        if a and b and a != b:
            edges.add((a[0], b[0]))
    return edges


def _box(x: float, y: float, w: float, h: float, text: str, fill: str, bold: bool = True) -> str:
    weight = ' font-weight="bold"' if bold else ""
    return (
        f'<rect x="{x:g}" y="{y:g}" width="{w:g}" height="{h:g}" rx="6" fill="{fill}" '
        f'stroke="#444"/><text x="{x + w / 2:g}" y="{y + h / 2 + 5:g}" text-anchor="middle"'
        f"{weight}>{escape(text)}</text>"
    )


def architecture_svg(graph: nx.DiGraph) -> str:
    centre = {}
    parts = []
    for i, (stage, title, handed) in enumerate(PIPELINE):
        x = LEFT + i * (BOX_W + GAP)
        centre[stage] = x + BOX_W / 2
        fill = "#fff4b3" if stage != "design_file" else "#e8e8e8"
        parts.append(_box(x, TOP, BOX_W, BOX_H, title, fill))
        if handed:
            ax = x + BOX_W
            parts.append(
                f'<line x1="{ax:g}" y1="{TOP + BOX_H / 2:g}" x2="{ax + GAP - 4:g}" '
                f'y2="{TOP + BOX_H / 2:g}" stroke="#222" stroke-width="2" marker-end="url(#a)"/>'
            )
            parts.append(
                f'<text x="{ax + GAP / 2:g}" y="{TOP + BOX_H + 18 + (i % 2) * 14:g}" '
                f'text-anchor="middle" font-size="11">{escape(handed)}</text>'
            )
    width = LEFT * 2 + len(PIPELINE) * BOX_W + (len(PIPELINE) - 1) * GAP
    span = width - 2 * LEFT
    parts.append(_box(LEFT, 20, span, 34, "studio/ and cli/: thin shells that call the library",
                      "#d9ecff"))  # fmt: skip
    centre.update({shell: LEFT + span / 2 for shell in SHELLS})
    paper_x = centre["grammar"] - BOX_W / 2
    parts.append(_box(paper_x, TOP + 90, centre["knit"] + BOX_W / 2 - paper_x, 30,
                      "paper/: the four paper hands, as data through these stages", "#e6f5e6",
                      bold=False))  # fmt: skip
    parts.append(_box(LEFT, TOP + 140, span, 28, "errors and files (atomic writes): under all",
                      "#eeeeee", bold=False))  # fmt: skip
    # every import between stages, as an arc above the main line (importer → imported)
    for source, target in sorted(stage_edges(graph)):
        if source in SHELLS or target in SHELLS or source == "paper" or target == "paper":
            continue
        if source not in centre or target not in centre:
            continue
        x1, x2 = centre[source], centre[target]
        lift = 18 + abs(x1 - x2) / 9
        parts.append(
            f'<path d="M{x1 - 8:g},{TOP} C{x1 - 8:g},{TOP - lift:g} {x2 + 8:g},{TOP - lift:g} '
            f'{x2 + 8:g},{TOP - 2}" fill="none" stroke="#999" marker-end="url(#g)"/>'
        )
    parts.append(
        f'<text x="{LEFT:g}" y="{TOP + 190:g}" font-size="11" fill="#666">grey: each import '
        "between stages (always to an earlier one); black: the data handed on</text>"
    )
    height = TOP + 200
    marker = (
        '<defs><marker id="a" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
        'markerHeight="7" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#222"/></marker>'
        '<marker id="g" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" '
        'orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#999"/></marker></defs>'
    )
    body = "\n".join(parts)
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="13">\n'
        f'{marker}\n<rect width="100%" height="100%" fill="white"/>\n{body}\n</svg>\n'
    )
