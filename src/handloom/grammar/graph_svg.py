"""A picture of the design graph in the style of the paper's figures, as SVG.

Non-terminals are green, terminals yellow. Palm parts sit on their grid cells; each finger grows
from its knuckle in the direction the knuckle points, forks fanning out across that direction.
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import escape

from handloom.grammar.design import ROOT, Design, Node, port_facing
from handloom.grammar.palm_grid import DIRECTION
from handloom.grammar.rules import is_terminal

CELL = 96.0  # px between palm cells
STEP = 56.0  # px between finger parts along a finger
SPREAD = 44.0  # px between neighbouring fingertips across a finger
RADIUS = 17.0
MARGIN = 48.0
NON_TERMINAL = "#7cc47c"
TERMINAL = "#f4d35e"
STROKE = "#333333"


@dataclass(frozen=True)
class _Placed:
    node: Node
    x: float
    y: float  # world coordinates: y up, like the grid


def _leaf_counts(design: Design) -> dict[int, int]:
    """Fingertips under each node (at least 1), children before parents: no recursion limit."""
    counts: dict[int, int] = {}
    for node in sorted(design.nodes.values(), key=lambda n: n.id, reverse=True):
        kids = [child.id for _, child in design.ordered_children(node)]
        counts[node.id] = max(1, sum(counts[k] for k in kids))
    return counts


def _layout(design: Design) -> dict[int, _Placed]:
    placed: dict[int, _Placed] = {}
    leaves = _leaf_counts(design)
    for node in design.nodes.values():
        if node.cell is not None:
            placed[node.id] = _Placed(node, node.cell[0] * CELL, node.cell[1] * CELL)
    for node in design.nodes.values():
        if node.cell is None:
            continue
        for port, child in design.ordered_children(node):
            if child.cell is None:
                side = port_facing(design.grammar, node, port) or node.facing or "up"
                _place_finger(design, child, placed, placed[node.id], DIRECTION[side], leaves)
    return placed


def _place_finger(
    design: Design,
    node: Node,
    placed: dict[int, _Placed],
    parent: _Placed,
    direction: tuple[int, int],
    leaves: dict[int, int],
) -> None:
    dx, dy = direction
    px, py = -dy, dx  # across the finger
    stack = [(node, parent.x + dx * STEP, parent.y + dy * STEP)]
    while stack:
        current, x, y = stack.pop()
        placed[current.id] = _Placed(current, x, y)
        kids = [child for _, child in design.ordered_children(current)]
        widths = [leaves[k.id] for k in kids]
        offset = -(sum(widths) - 1) / 2
        for child, width in zip(kids, widths, strict=True):
            across = (offset + (width - 1) / 2) * SPREAD if len(kids) > 1 else 0.0
            stack.append((child, x + dx * STEP + px * across, y + dy * STEP + py * across))
            offset += width


def render_svg(design: Design, title: str = "") -> str:
    """The design graph as a standalone SVG document."""
    placed = _layout(design)
    xs = [p.x for p in placed.values()]
    ys = [p.y for p in placed.values()]
    min_x, max_x = min(xs) - CELL / 2, max(xs) + CELL / 2
    min_y, max_y = min(ys) - CELL / 2 - 24, max(ys) + CELL / 2
    width = max(max_x - min_x + 2 * MARGIN, 320.0)
    height = max_y - min_y + 2 * MARGIN + 56

    def sx(x: float) -> float:
        return round(x - min_x + MARGIN + (width - (max_x - min_x + 2 * MARGIN)) / 2, 1)

    def sy(y: float) -> float:
        return round(max_y - y + MARGIN + 40, 1)

    out: list[str] = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="Helvetica, Arial, sans-serif">',
        f'<rect width="{width:.0f}" height="{height:.0f}" fill="#ffffff"/>',
    ]
    heading = title or "design graph"
    palm = design.palm_symbol()
    if not design.palm_closed:
        free = len(design.free_palm_slots())
        palm = f"{palm}, k = {free}" if design.palm_formed else f"{palm} (palm grammar)"
    status = "complete" if design.complete else "open: " + ", ".join(design.open_symbols())
    out.append(f'<text x="12" y="22" font-size="15" font-weight="bold">{escape(heading)}</text>')
    out.append(
        f'<text x="12" y="40" font-size="12" fill="#555555">palm {escape(palm)} · '
        f"{escape(status)}</text>"
    )
    for node in design.nodes.values():  # the grid cells under the palm parts
        if node.cell is not None:
            p = placed[node.id]
            out.append(
                f'<rect class="cell" x="{sx(p.x) - CELL / 2 + 4}" y="{sy(p.y) - CELL / 2 + 4}" '
                f'width="{CELL - 8}" height="{CELL - 8}" rx="6" fill="#f2f2f2" stroke="#dddddd"/>'
            )
    root = placed[ROOT]
    mount = design.grammar.port_spec(root.node.symbol, "down")
    if mount is not None and mount.kind == "mount":
        out.append(
            f'<rect x="{sx(root.x) - 26}" y="{sy(root.y) + CELL / 2 - 2}" width="52" height="8" '
            f'fill="#888888"/><text x="{sx(root.x)}" y="{sy(root.y) + CELL / 2 + 20}" '
            f'font-size="10" text-anchor="middle" fill="#666666">mount</text>'
        )
    for node in design.nodes.values():  # edges, under the nodes
        if node.parent is None:
            continue
        a, b = placed[node.parent], placed[node.id]
        out.append(
            f'<line class="edge" x1="{sx(a.x)}" y1="{sy(a.y)}" x2="{sx(b.x)}" y2="{sy(b.y)}" '
            f'stroke="{STROKE}" stroke-width="2"/>'
        )
        if node.turn:  # beside the edge's middle, clear of the line and the nodes
            mx, my = (sx(a.x) + sx(b.x)) / 2, (sy(a.y) + sy(b.y)) / 2
            level = abs(b.x - a.x) > abs(b.y - a.y)
            tx, ty, anchor = (mx, my - 7, "middle") if level else (mx + 7, my + 4, "start")
            out.append(
                f'<text class="turn" x="{tx:.1f}" y="{ty:.1f}" font-size="10" fill="#aa3333" '
                f'text-anchor="{anchor}">{node.turn}°</text>'
            )
    for p in placed.values():
        fill = TERMINAL if is_terminal(p.node.symbol) else NON_TERMINAL
        label = p.node.symbol + (
            str(p.node.branches) if p.node.branches and not is_terminal(p.node.symbol) else ""
        )
        out.append(
            f'<g class="node" data-node="{escape(p.node.name)}" '
            f'data-terminal="{str(is_terminal(p.node.symbol)).lower()}">'
            f'<circle cx="{sx(p.x)}" cy="{sy(p.y)}" r="{RADIUS}" fill="{fill}" '
            f'stroke="{STROKE}" stroke-width="1.5"/>'
            f'<text x="{sx(p.x)}" y="{sy(p.y) + 5}" font-size="15" font-weight="bold" '
            f'text-anchor="middle">{escape(label)}</text>'
            f'<text x="{sx(p.x) + RADIUS - 2}" y="{sy(p.y) + RADIUS + 8}" font-size="9" '
            f'fill="#555555">{p.node.id}</text></g>'
        )
    legend_y = height - 18
    out.append(
        f'<circle cx="20" cy="{legend_y - 4}" r="7" fill="{NON_TERMINAL}" stroke="{STROKE}"/>'
        f'<text x="32" y="{legend_y}" font-size="11">non-terminal</text>'
        f'<circle cx="122" cy="{legend_y - 4}" r="7" fill="{TERMINAL}" stroke="{STROKE}"/>'
        f'<text x="134" y="{legend_y}" font-size="11">terminal</text>'
        f'<text x="200" y="{legend_y}" font-size="11" fill="#555555">'
        f"small number: node id · red: joint turn</text>"
    )
    out.append("</svg>")
    return "\n".join(out) + "\n"
