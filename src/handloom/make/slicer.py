"""Print time and material from a real slicer (PrusaSlicer), when one is installed."""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from handloom.errors import HandloomError
from handloom.parts.dimensions import DIMENSIONS


class SlicerError(HandloomError):
    """The slicer is missing, failed, or wrote G-code without its estimates."""


@dataclass(frozen=True)
class SliceEstimate:
    minutes: float
    filament_g: float | None  # from the slicer's grams, or its cm³ at Onyx's density
    filament_mm: float | None


def find_slicer() -> str | None:
    return shutil.which("prusa-slicer") or shutil.which("prusa-slicer-console")


_TIME = re.compile(r";\s*estimated printing time \(normal mode\)\s*=\s*(.+)")
_GRAMS = re.compile(r";\s*(?:total )?filament used \[g\]\s*=\s*([0-9.]+)")
_MM = re.compile(r";\s*filament used \[mm\]\s*=\s*([0-9.]+)")
_CM3 = re.compile(r";\s*filament used \[cm3\]\s*=\s*([0-9.]+)")


def parse_gcode_estimates(gcode: str, source: str = "G-code") -> SliceEstimate:
    """The slicer's estimates from the comments in its G-code footer."""
    time_match = _TIME.search(gcode)
    if time_match is None:
        raise SlicerError(f"{source}: no '; estimated printing time (normal mode) = ...' line")
    minutes = 0.0
    for amount, unit in re.findall(r"(\d+)\s*([dhms])", time_match.group(1)):
        minutes += int(amount) * {"d": 1440.0, "h": 60.0, "m": 1.0, "s": 1 / 60}[unit]
    grams_match, mm, cm3 = _GRAMS.search(gcode), _MM.search(gcode), _CM3.search(gcode)
    grams = float(grams_match.group(1)) if grams_match else 0.0
    if grams == 0.0 and cm3 is not None:
        # PrusaSlicer's default profile has no filament density: it reports 0 g but the volume.
        grams = round(float(cm3.group(1)) * DIMENSIONS.onyx_density, 2)
    return SliceEstimate(
        minutes=round(minutes, 2),
        filament_g=grams or None,
        filament_mm=float(mm.group(1)) if mm else None,
    )


def slice_part(
    stl: Path, gcode: Path, slicer: str | None = None, bed: tuple[float, float, float] | None = None
) -> SliceEstimate:
    executable = slicer or find_slicer()
    if executable is None:
        raise SlicerError(
            "--slice needs PrusaSlicer: install it (Debian: apt install prusa-slicer)"
        )
    command = [executable, "--export-gcode", str(stl), "--output", str(gcode)]
    if bed is not None:  # the printer profile's bed, not PrusaSlicer's default one
        x, y, z = bed
        command += [
            "--bed-shape",
            f"0x0,{x:g}x0,{x:g}x{y:g},0x{y:g}",
            "--max-print-height",
            f"{z:g}",
        ]
        command += ["--center", f"{x / 2:g},{y / 2:g}"]
    result = subprocess.run(
        command,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if result.returncode != 0 or not gcode.exists():
        raise SlicerError(
            f"PrusaSlicer failed on {stl.name}: {(result.stderr or result.stdout).strip()[-400:]}"
        )
    return parse_gcode_estimates(gcode.read_text(errors="replace"), gcode.name)
