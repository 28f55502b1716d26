"""Rewrite tests/data/reference_dat: each program handloom writes for the reference cases (and
the random knitout), with the DAT the reference back end writes for it, both gzipped.

    KNITOUT_TO_DAT=/path/to/knitout-to-dat.js python tests/regenerate_reference_dat.py
    python tests/regenerate_reference_dat.py /path/to/knitout-to-dat.js     (or: make reference-dat)

Without Node or the script it says why and changes nothing. Run it whenever handloom's knitout
changes (tests/test_dat_reference.py says when); the files only change when a program does.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import sys
from itertools import chain

import reference_back_end
from reference_dat_cases import DATA, handloom_programs, random_programs


def _gzip(data: bytes) -> bytes:
    return gzip.compress(data, compresslevel=9, mtime=0)  # no time stamp: reruns do not diff


def main(argv: list[str]) -> int:
    argument = argv[1] if len(argv) > 1 else None
    why = reference_back_end.unavailable(argument)
    if why:
        print(f"skipped, nothing written: {why}", file=sys.stderr)
        return 0
    script = reference_back_end.script(argument)
    assert script is not None
    cases = dict(chain(handloom_programs(), random_programs()))
    # every case through the reference first, so a program it refuses leaves the old data alone
    dats = {name: reference_back_end.reference_dat(knitout, name, argument)
            for name, knitout in cases.items()}  # fmt: skip
    DATA.mkdir(parents=True, exist_ok=True)
    for old in chain(DATA.glob("*.k.gz"), DATA.glob("*.dat.gz")):
        old.unlink()
    for name, knitout in cases.items():
        (DATA / f"{name}.k.gz").write_bytes(_gzip(knitout.encode("utf-8")))
        (DATA / f"{name}.dat.gz").write_bytes(_gzip(dats[name]))
        print(f"{name}: {len(knitout.splitlines())} knitout lines, {len(dats[name])} DAT bytes")
    made_by = {
        "reference": "knitout-to-dat.js (CMU Textiles Lab, knitout-backend-swg)",
        "sha256": hashlib.sha256(script.read_bytes()).hexdigest(),
        "cases": sorted(cases),
    }
    (DATA / "made_by.json").write_text(json.dumps(made_by, indent=1) + "\n", encoding="utf-8")
    print(f"{len(cases)} cases written to {DATA}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
