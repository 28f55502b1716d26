"""Reading text files with clear errors, and atomic writes: a reader sees the old file or the new
one, never half of either."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from handloom.errors import HandloomError


def read_text(path: Path, what: str, error: type[HandloomError]) -> str:
    """A UTF-8 file's text; ``error`` names the file and the problem (``what``: "design file")."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError as problem:
        raise error(f"{path}: cannot read the {what}: {problem.strerror}") from None
    except UnicodeDecodeError as problem:
        raise error(f"{path}: not UTF-8 text (byte {problem.start})") from None
    except ValueError as problem:  # e.g. a NUL character in the path
        raise error(f"{path!r}: cannot read the {what}: {problem}") from None


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write to a temporary file beside ``path``, flush it to disk, then rename it over ``path``."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        move_into_place(Path(tmp), path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def move_into_place(tmp: Path, path: Path) -> None:
    """Rename a finished temporary file over ``path``, with the mode ``path`` had (or a new
    file's, by the umask: mkstemp makes its files private)."""
    if path.exists():
        os.chmod(tmp, path.stat().st_mode & 0o777)
    else:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))
