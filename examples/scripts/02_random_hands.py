"""Explore the design space: draw random complete hands and tally what they are made of.

.venv/bin/python examples/scripts/02_random_hands.py [COUNT]
"""

from __future__ import annotations

import sys
from collections import Counter

from handloom import reference_grammar
from handloom.grammar.random_derivation import random_design


def main() -> None:
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    grammar = reference_grammar()
    keys = set()
    parts: Counter[str] = Counter()
    tips: Counter[int] = Counter()
    for seed in range(count):
        design = random_design(grammar, seed, size=30)
        keys.add(design.key())
        parts.update(design.counts())
        tips[len(design.fingertips())] += 1
    print(f"{count} random hands, {len(keys)} distinct")
    print("parts drawn:", dict(parts.most_common()))
    print("hands by fingertips:", dict(sorted(tips.items())))


if __name__ == "__main__":
    main()
