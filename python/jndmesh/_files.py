"""Atomic file output, shared by every writer of the package: write to a temporary name beside the
target, give it the permissions an ordinary new file gets, then rename. An error or an interruption
leaves no partial file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable, Union


def _umask() -> int:
    # Read once: os.umask can only be read by setting it, which would race with other threads.
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


def atomic_write(path: Union[str, os.PathLike], write: Callable[[Path], None], parents: bool = True) -> Path:
    """Call ``write(tmp)`` to fill a temporary file beside ``path``, then rename it to ``path``.
    ``parents``: create missing parent folders first."""
    path = Path(path)
    # Through a symbolic link to the file it names (the rename replaced the link itself).
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    # The rename would replace a device, FIFO or socket (or a link to one) with a regular file.
    if path.exists() and not path.is_file() and not path.is_dir():
        from . import _core

        raise _core.MeshIOError(f"'{path}': not a regular file (a device, FIFO or socket): refusing to replace it")
    try:
        if parents:
            path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".jndmesh-tmp-", suffix=path.suffix)
    except OSError as exc:  # named by the path asked for, not by the temporary file
        _cannot_write(path, exc)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; an output is an ordinary file
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)  # the content reaches the disk before the name does (a crash keeps old or new)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        _cannot_write(path, exc)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _cannot_write(path: Path, exc: OSError):
    """MeshIOError naming ``path`` (an OSError from writing its temporary file names that file)."""
    from . import _core

    if isinstance(exc, _core.MeshIOError):
        raise exc
    raise _core.MeshIOError(f"'{path}': cannot write it ({exc.strerror or exc})") from None
