"""The reference knitout → DAT back end (CMU's knitout-to-dat.js), run with Node where it is.

It is never part of handloom: point ``KNITOUT_TO_DAT`` at a copy of the script (for example
``tests/resources/knitout-to-dat.js`` in mhofmann-Khoury/knitout_to_dat_python).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

VARIABLE = "KNITOUT_TO_DAT"


def script(argument: str | None = None) -> Path | None:
    """The reference script named by ``argument`` or the environment, if it is there."""
    named = argument or os.environ.get(VARIABLE)
    return Path(named) if named and Path(named).is_file() else None


def node() -> str | None:
    return shutil.which("node") or shutil.which("nodejs")


def unavailable(argument: str | None = None) -> str | None:
    """Why the reference back end cannot run here, or None if it can."""
    if script(argument) is None:
        named = argument or os.environ.get(VARIABLE)
        if named:
            return f"the reference back end {named} (from {VARIABLE}) is not a file"
        return f"{VARIABLE} is not set to the reference back end's knitout-to-dat.js"
    if node() is None:
        return "Node (node or nodejs) is not on the PATH to run the reference back end"
    return None


def reference_dat(knitout: str, name: str = "program", argument: str | None = None) -> bytes:
    """The DAT the reference back end writes for this knitout; raises with its message if it
    refuses the program."""
    found, runner = script(argument), node()
    if found is None or runner is None:
        raise RuntimeError(unavailable(argument))
    with tempfile.TemporaryDirectory() as folder:
        source, target = Path(folder) / f"{name}.k", Path(folder) / f"{name}.dat"
        source.write_text(knitout, encoding="utf-8")
        run = subprocess.run([runner, str(found), str(source), str(target)],
                             capture_output=True, text=True, check=False)  # fmt: skip
        if run.returncode != 0 or not target.exists():
            said = (run.stderr or run.stdout).strip()
            raise RuntimeError(f"the reference back end refused {name}: {said}")
        return target.read_bytes()
