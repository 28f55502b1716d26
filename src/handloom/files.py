"""Reading text files with clear errors, and atomic writes: a reader sees the old file or the new
one, never half of either; a folder written whole beside its target and swapped in the same way."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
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


class FolderRefused(HandloomError):
    """A folder that writing a whole package would replace, and must not."""


def check_replaceable_folder(folder: Path, mark: str, what: str, keep: Path | None = None) -> None:
    """Refuse a folder that a whole package (``what``, with ``mark`` at its top) must not
    replace: a file, the working folder or one holding it, a folder that holds files but not
    ``mark`` (someone else's), or one that holds ``keep`` (the design it is made from)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise FolderRefused(f"{folder}: exists and is not a folder")
    resolved, here = folder.resolve(), Path.cwd().resolve()
    if resolved == here or resolved in here.parents:
        raise FolderRefused(
            f"{folder}: is the working folder or holds it; the {what} replaces its folder "
            "whole, so write it into a new folder inside it (-o NAME)"
        )
    if keep is not None and resolved in Path(keep).resolve().parents:
        raise FolderRefused(
            f"{folder}: holds the design file {keep}; the {what} replaces its folder whole, so "
            "write it into another folder"
        )
    if folder.is_dir() and any(folder.iterdir()) and not (folder / mark).is_file():
        raise FolderRefused(
            f"{folder}: holds files but is not a {what} (no {mark}); the {what} replaces its "
            f"folder whole, so write it into a new or empty folder, or over a {what}"
        )


# Linux's renameat2(2) flag that swaps two paths in one step; elsewhere two renames do it.
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two existing paths in one atomic step, if the system can (True), else False."""
    import ctypes
    import ctypes.util
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]  # fmt: skip
    done = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return bool(done == 0)


def swap_folder_into_place(staging: Path, target: Path) -> None:
    """Put the finished folder ``staging`` at ``target``, replacing what was there: a reader
    sees the old folder whole or the new one whole (swapped in one step where Linux can, else
    the old one renamed aside and the new one renamed in, the old put back if that fails)."""
    if not target.exists():
        staging.rename(target)
        return
    if _exchange(staging, target):
        shutil.rmtree(staging, ignore_errors=True)  # now the old folder
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
    old.rmdir()
    target.rename(old)
    try:
        staging.rename(target)
    except BaseException:
        old.rename(target)
        raise
    shutil.rmtree(old, ignore_errors=True)


LOCK_SUFFIX = ".lock"  # beside each staging folder, held (flock) while it is written


def _hold(lock: Path) -> int | None:
    """Open ``lock`` and take its lock without waiting: the descriptor, or None if another
    process holds it (or the system has no flock: then every staging folder counts as live)."""
    try:
        import fcntl
    except ImportError:  # not a POSIX system
        return None
    descriptor = os.open(lock, os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(descriptor)
        return None
    return descriptor


def sweep_stale_staging(target: Path) -> list[Path]:
    """Remove the staging folders beside ``target`` that no live process is writing: those of
    a build killed outright (SIGKILL, a power cut), which no ``finally`` could remove. A staging
    folder's writer holds the lock file beside it for as long as it runs; the system lets it go
    when the writer dies. Returns the folders removed."""
    removed = []
    for folder in sorted(target.parent.glob(f".{target.name}.*.staging")):
        lock = folder.with_name(folder.name + LOCK_SUFFIX)
        if not lock.exists():
            continue  # not one of ours, or its writer has not locked it yet
        descriptor = _hold(lock)
        if descriptor is None:
            continue  # live
        try:
            shutil.rmtree(folder, ignore_errors=True)
            lock.unlink(missing_ok=True)
            removed.append(folder)
        finally:
            os.close(descriptor)
    return removed


@contextmanager
def staged_folder(target: Path) -> Iterator[Path]:
    """A fresh hidden folder beside ``target`` to write a whole package into; when the block
    ends normally it replaces ``target`` (:func:`swap_folder_into_place`), and on any exception,
    Ctrl-C included, it is removed and ``target`` is left as it was. Staging folders left by a
    build that was killed outright are removed first (:func:`sweep_stale_staging`)."""
    target = Path(target).resolve()  # "out/." is "out"; through a link, the folder it names
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    sweep_stale_staging(target)
    handle, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".staging" + LOCK_SUFFIX,
                                    dir=parent)  # fmt: skip
    os.close(handle)
    lock = Path(name)
    descriptor = _hold(lock)  # taken before the folder exists: a sweep never sees it unlocked
    staging = lock.with_name(lock.name[: -len(LOCK_SUFFIX)])
    try:
        staging.mkdir()
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # a package's folder, not a private one
        yield staging
        swap_folder_into_place(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        lock.unlink(missing_ok=True)
        if descriptor is not None:
            os.close(descriptor)
