"""Atomic output files and early checks of output locations (layer 0: no package imports).

Every file vibrosync writes goes first to a temporary name in the target folder, is
flushed and fsync'ed, and is renamed onto its final name with :func:`os.replace` (atomic
on POSIX within one file system).  A failure at any point (full disk, read-only mount,
Ctrl-C) therefore leaves the previous file, or nothing, never a truncated one; the
temporary file is removed.  :class:`~vibrosync.errors.OutputError` carries one line that
names the file, the reason and what to do.

The ``check_*`` functions let long computations fail in a second, before they start,
when their output cannot be written.
"""

from __future__ import annotations

import errno
import os
import secrets
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from vibrosync.errors import OutputError, ParameterError

__all__ = [
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_with",
    "check_output_dir",
    "check_output_file",
    "free_bytes",
    "available_memory",
    "output_error",
]

_HINTS = {
    errno.ENOSPC: "the disk is full; free some space or choose another folder",
    errno.EDQUOT: "the disk quota is exceeded; free some space or choose another folder",
    errno.EROFS: "the file system is read-only; choose another folder",
    errno.EACCES: "permission denied; choose a folder you can write to",
    errno.EPERM: "permission denied; choose a folder you can write to",
    errno.ENOENT: "the folder does not exist; create it or choose another one",
    errno.ENOTDIR: "a part of the path is a file, not a folder; choose another path",
    errno.EISDIR: "it is a folder; give a file name",
    errno.ENAMETOOLONG: "the name is too long; choose a shorter path",
}


def output_error(what: str, path: str | os.PathLike[str], exc: OSError) -> OutputError:
    """An :class:`OutputError` for ``exc`` raised while writing ``what`` at ``path``."""
    reason = exc.strerror or type(exc).__name__
    hint = _HINTS.get(exc.errno or 0, "check the path and the free space")
    err = OutputError(f"cannot write {what} {str(path)!r}: {reason} ({hint})")
    err.errno = exc.errno
    return err


def _fsync_dir(folder: Path) -> None:
    # Make the rename itself durable; not every file system supports fsync on a folder.
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "wb", *, what: str = "file", **kwargs: Any
) -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path``; on a clean exit it replaces ``path``.

    ``mode`` is ``"wb"`` or ``"w"`` (text: ``encoding`` etc. in ``kwargs``).  Any exception
    inside the block (or in flushing, syncing, renaming) removes the temporary file and
    leaves ``path`` as it was; an :class:`OSError` becomes an :class:`OutputError`.
    """
    if mode not in ("wb", "w"):
        raise ParameterError(f"mode = {mode!r}: expected 'wb' or 'w'")
    target = Path(path)
    if target.is_dir():
        raise output_error(what, target, IsADirectoryError(errno.EISDIR, "Is a directory"))
    folder = target.parent
    try:
        fd, tmp = _create_temporary(folder, target.name)
    except OSError as exc:
        raise output_error(what, target, exc) from None
    try:
        try:
            fh = os.fdopen(fd, mode, **kwargs)
        except BaseException:
            os.close(fd)
            raise
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OutputError):
            raise
        raise output_error(what, target, exc) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(folder)


def _create_temporary(folder: Path, name: str) -> tuple[int, Path]:
    """A new file ``.NAME.RANDOM.tmp`` in ``folder``, created with mode 0o666 so that the
    umask applies as for any file the user writes (``mkstemp`` would make it 0o600, and
    reading the umask means changing it, which other threads would see)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = folder / f".{name}.{secrets.token_hex(6)}.tmp"
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(folder))


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *, what: str = "file") -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_open`)."""
    with atomic_open(path, "wb", what=what) as fh:
        fh.write(data)
    return Path(path)


def atomic_write_text(
    path: str | os.PathLike[str], text: str, *, what: str = "file", encoding: str = "utf-8"
) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`)."""
    with atomic_open(path, "w", what=what, encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def atomic_write_with(
    path: str | os.PathLike[str], writer: Callable[[IO[bytes]], None], *, what: str = "file"
) -> Path:
    """Call ``writer(fh)`` on a binary temporary file, then rename it onto ``path``."""
    with atomic_open(path, "wb", what=what) as fh:
        writer(fh)
    return Path(path)


def _probe(folder: Path, what: str, shown: Path) -> None:
    """Create and remove a file in ``folder``: the one test that covers read-only mounts,
    permissions and a full disk alike (``os.access`` misses some of them for root)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".vibrosync-probe.", dir=folder)
    except OSError as exc:
        raise output_error(what, shown, exc) from None
    try:
        try:
            os.write(fd, b"\0" * 4096)  # ENOSPC shows only once a block is allocated
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise output_error(what, shown, exc) from None
    finally:
        Path(name).unlink(missing_ok=True)


def check_output_file(path: str | os.PathLike[str], *, what: str = "output file") -> Path:
    """Fail now (:class:`OutputError`) unless a file can be written at ``path``.

    The folder must exist and be writable; ``path`` must not be a folder.  Nothing is
    left behind.
    """
    target = Path(path)
    if target.is_dir():
        raise output_error(what, target, IsADirectoryError(errno.EISDIR, "Is a directory"))
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.exists():
        raise output_error(what, target, FileNotFoundError(errno.ENOENT, "No such folder"))
    if not folder.is_dir():
        raise output_error(what, target, NotADirectoryError(errno.ENOTDIR, "Not a directory"))
    _probe(folder, what, target)
    return target


def check_output_dir(
    path: str | os.PathLike[str], *, what: str = "output folder", create: bool = True
) -> Path:
    """Fail now (:class:`OutputError`) unless files can be written in folder ``path``.

    With ``create`` the folder (and missing parents) is created; a path that exists as a
    file is refused.
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise output_error(
            what, folder, NotADirectoryError(errno.ENOTDIR, "Exists and is not a folder")
        )
    if not folder.exists():
        if not create:
            raise output_error(what, folder, FileNotFoundError(errno.ENOENT, "No such folder"))
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise output_error(what, folder, exc) from None
    _probe(folder, what, folder)
    return folder


def free_bytes(path: str | os.PathLike[str]) -> int | None:
    """Bytes available to this user on the file system holding ``path`` (None: unknown)."""
    try:
        st = os.statvfs(path)
    except OSError:
        return None
    return int(st.f_bavail) * int(st.f_frsize)


def available_memory() -> int | None:
    """Memory available for new allocations, bytes (Linux ``MemAvailable``; None: unknown)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None
