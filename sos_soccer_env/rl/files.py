"""The files an RL run keeps: atomic writes, and the lock on its output directory.

Every file ``sos-baselines`` keeps (models, checkpoints, curves, run records) is
written to a temporary file in the same directory, flushed to disk (fsync), then
renamed over the old one (``os.replace``) and the directory synced: a kill at any
instant leaves the old file or the new one, never a torn one. Temporary files are
named ``.NAME.PID.tmp``; a killed writer's are removed by the next run in the
directory (``remove_stale_temporaries``).

``lock_directory`` holds an OS lock (``flock``) on the directory itself for as long
as a command works in it: a second command on the same directory is refused, and
the lock goes when the process ends, however it ends (a lock file could be deleted
under a running command; the directory cannot, while it holds the run).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any, Callable

TEMP_SUFFIX = ".tmp"


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}{TEMP_SUFFIX}")


def sync_directory(path: Path) -> None:
    """Makes the directory's entries (a rename) durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic(path: str | Path, write: Callable[[IO[bytes]], Any]) -> None:
    """``write(f)`` into a temporary file beside ``path``, then renamed onto it."""
    path = Path(path)
    tmp = _temporary(path)
    try:
        with open(tmp, "wb") as f:
            write(f)  # some writers close the file (Stable-Baselines3's save)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    sync_directory(path.parent)


def write_bytes(path: str | Path, data: bytes) -> None:
    write_atomic(path, lambda f: f.write(data))


def write_text(path: str | Path, text: str) -> None:
    write_bytes(path, text.encode())


def write_json(path: str | Path, data: Any, indent: int = 1) -> None:
    write_text(path, json.dumps(data, indent=indent) + "\n")


def copy(source: str | Path, destination: str | Path) -> None:
    """An atomic copy: ``destination`` is the old file or the whole of ``source``."""
    with open(source, "rb") as src:
        write_atomic(destination, lambda f: shutil.copyfileobj(src, f))


def publish(source: str | Path, destination: str | Path) -> None:
    """``destination`` becomes ``source``'s content at once (a hard link renamed onto
    it, or an atomic copy where links are not possible); ``source`` stays."""
    source, destination = Path(source), Path(destination)
    tmp = _temporary(destination)
    tmp.unlink(missing_ok=True)
    try:
        os.link(source, tmp)
    except OSError:
        copy(source, destination)
        return
    try:
        os.replace(tmp, destination)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    sync_directory(destination.parent)


def remove_stale_temporaries(directory: Path) -> None:
    """Removes the temporary files a killed writer left (under the lock: no other
    writer is running)."""
    for tmp in directory.rglob(f".*{TEMP_SUFFIX}"):
        if tmp.is_file():
            tmp.unlink(missing_ok=True)


class DirectoryBusy(ValueError):
    """Another command holds the directory's lock."""


@contextlib.contextmanager
def lock_directory(directory: str | Path, command: str) -> Iterator[None]:
    """Holds an exclusive ``flock`` on ``directory`` (which must exist) while the block
    runs; ``DirectoryBusy`` names the directory when another process holds it."""
    directory = Path(directory)
    fd = os.open(directory, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            raise DirectoryBusy(
                f"{directory} is in use by another {command} command (it holds the "
                "directory's lock); wait for it to finish, or give another --out"
            ) from None
        yield
    finally:
        os.close(fd)
