"""The table of docs/motor-box.md: ``handloom random --seed N`` for N = 1..50 at each size, and
the held-out grammar-limit hands (``held_out_hands.py``), each built as ``handloom build``
builds it on the default printer (Markforged Mark Two) with the default flange: its driven
joints (servos), where the box sits, how many pieces the box prints in, and whether every
check passes (or, for a hand never offered, why not).

It takes a while (a build is seconds to a minute): results are kept by design key in a JSON
file, so a run that stops carries on where it was, and a design drawn again is built once.

    PYTHONPATH=src .venv/bin/python tests/motor_box_table.py --cache build/box-table.json
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from handloom.errors import HandloomError
from handloom.grammar.design import Design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.make.build import build
from handloom.parts.fitting_steps import collision_of
from held_out_hands import HELD_OUT

SIZES = (2, 6, 12, 24, 40)
SEEDS = range(1, 51)
Row = dict[str, object]


def build_row(design: Design) -> Row:
    """Build ``design`` as ``handloom build`` does (no pictures, no knitting to check)."""
    start = time.monotonic()
    driven = sum(j.driven for j in design.joints())
    try:
        with tempfile.TemporaryDirectory() as folder:
            result = build(design, Path(folder), pictures=False, check_knitting=False)
    except HandloomError as error:
        return {"motors": driven, "builds": False, "why": str(error), "seconds": 0.0}
    box = result.box
    pieces = sum(p.name.startswith("motor-box") for p in box.parts) if box else 0
    problems = result.problems
    return {
        "motors": driven,
        "pieces": pieces,
        "where": "behind the palm" if box is not None and box.mount.tiered else "under the wrist",
        "builds": not problems,
        "why": problems[0] if problems else "",
        "problems": len(problems),
        "seconds": round(time.monotonic() - start, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=Path("build/box-table.json"))
    parser.add_argument("--merge", type=Path, nargs="*", default=[], help="more caches to read")
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)))
    parser.add_argument("--seeds", type=int, default=max(SEEDS))
    parser.add_argument("--retry-failed", action="store_true", help="build failed rows again")
    parser.add_argument("--markdown", type=Path, help="write the table here")
    parser.add_argument(
        "--cached-only", action="store_true", help="build nothing: rows not built say so"
    )
    args = parser.parse_args()
    cache: dict[str, Row] = {}
    for path in [args.cache, *args.merge]:
        if path.exists():
            cache |= json.loads(path.read_text())

    def row_for(key: str, make: object) -> Row:
        known = cache.get(key)
        if args.cached_only:
            return known or {"motors": "", "builds": False, "why": "not built yet"}
        if known is None or (args.retry_failed and not known.get("builds")):
            assert callable(make)
            cache[key] = make()
            args.cache.parent.mkdir(parents=True, exist_ok=True)
            args.cache.write_text(json.dumps(cache, indent=1, sort_keys=True))
        return cache[key]

    grammar = reference_grammar()
    lines = [
        "| design | motors | box | pieces | builds |",
        "|---|---|---|---|---|",
    ]
    for size in (int(s) for s in args.sizes.split(",")):
        for seed in range(1, args.seeds + 1):
            design = random_design(grammar, seed, size=size, veto=collision_of)
            row = row_for(design.key(), lambda d=design: build_row(d))
            lines.append(_line(f"`random --size {size} --seed {seed}`", row))
            print(lines[-1], flush=True)
    for name, grow in HELD_OUT.items():
        grown = grow()
        if grown.refused is not None:
            driven = sum(j.driven for j in grown.design.joints())
            lines.append(f"| {name} | {driven} offered | | | never offered: {grown.refused} |")
            continue
        row = row_for(grown.design.key(), lambda g=grown: build_row(g.design))
        lines.append(_line(name, row))
        print(lines[-1], flush=True)
    if args.markdown:
        args.markdown.write_text("\n".join(lines) + "\n")


def _line(name: str, row: Row) -> str:
    verdict = "yes" if row["builds"] else f"**no**: {row['why']}"
    where, pieces = row.get("where", ""), row.get("pieces", "")
    return f"| {name} | {row['motors']} | {where} | {pieces} | {verdict} |"


if __name__ == "__main__":
    main()
