"""File output that destroys nothing: checked before the work, written whole, committed together.

Every file aeroflex writes goes through here. An output is checked when a command starts (it must be
a regular file, or not exist yet, in an existing, writable folder), its bytes go to a temporary file
beside it, and only when the whole command has succeeded are the temporaries renamed over the
targets. A failed or interrupted run leaves every existing file as it was. New files get the mode a
plain ``open(path, "w")`` would give (``0o666`` less the umask); a replaced file keeps its mode.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .errors import ParameterError

__all__ = [
    "OutputFiles",
    "COMMITTED",
    "check_output",
    "file_mode",
    "folder_mode",
    "strict_json",
    "write_bytes",
    "write_text",
]


_DEFERRED = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM back while files are created, renamed or removed, so that an interrupt
    lands before or after, never between a file and its bookkeeping."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode(path: Path) -> int:
    """Mode a plain write to `path` would leave: the existing file's, or ``0o666`` less the umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        return 0o666 & ~_umask()


def folder_mode() -> int:
    """Mode of a folder made by ``os.mkdir``: ``0o777`` less the umask."""
    return 0o777 & ~_umask()


def check_output(path: str | Path, name: str = "path") -> Path:
    """The output path resolved (symbolic links followed), or a `ParameterError` naming `name`.

    The target must be a regular file or not exist, and its folder must exist; whether the folder
    is writable is found out by `OutputFiles.add`, which creates the temporary file there.
    """
    text = str(path)
    if not text.strip():
        raise ParameterError(f"{name} = {text!r}: an empty path; give a file name")
    try:
        target = Path(os.path.realpath(os.path.expanduser(text)))
        if target.is_dir():
            raise ParameterError(f"{name} = {text!r}: is a directory; give a file name")
        if target.exists() and not target.is_file():
            raise ParameterError(f"{name} = {text!r}: exists and is not a regular file")
        folder = target.parent
        if not folder.is_dir():
            what = "is not a directory" if folder.exists() else "does not exist"
            raise ParameterError(f"{name} = {text!r}: its folder {str(folder)!r} {what}")
    except OSError as exc:  # a name too long for the file system, a loop of links
        raise ParameterError(f"{name} = {_shown(text)}: {exc.strerror}") from None
    return target


def _shown(text: str, limit: int = 80) -> str:
    """A path as a message shows it: quoted, and cut in the middle past `limit` characters."""
    return repr(text) if len(text) <= limit else repr(f"{text[: limit // 2]}...{text[-limit // 2 :]}")


COMMITTED: list[str] = []
"""The output files this process has renamed into place, in order (the command line empties it at its start)."""


class OutputFiles:
    """The files one command writes: checked first, staged beside their targets, renamed at the end.

    Use as a context manager: the staged files are committed when the block ends normally and
    discarded when it raises. With ``counted=False`` (a cache's entries) they are not the command's
    outputs, and an interrupt does not name them among the files written (`COMMITTED`).

    Examples
    --------
    >>> with OutputFiles() as out:                      # doctest: +SKIP
    ...     png = out.add("locus.png", "--out")
    ...     # ... the long computation ...
    ...     out.write(png, figure_bytes)
    """

    def __init__(self, counted: bool = True) -> None:
        self._staged: dict[Path, Path] = {}
        self._counted = counted

    def add(self, path: str | Path, name: str = "path") -> Path:
        """Check an output and stage a temporary file for it; returns the target path."""
        target = check_output(path, name)
        if target in self._staged:
            raise ParameterError(f"{name} = {str(path)!r}: the same file is given for two outputs")
        with _signals_deferred():  # a temporary file is never left untracked by Ctrl-C or SIGTERM
            try:
                fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".aeroflex-", suffix=".tmp")
            except OSError as exc:
                raise ParameterError(
                    f"{name} = {_shown(str(path))}: cannot write there ({exc.strerror})"
                ) from None
            os.close(fd)
            self._staged[target] = Path(tmp)
        return target

    def write(self, target: Path, data: bytes | str) -> None:
        """Write the whole content of a staged output (text as UTF-8)."""
        raw = data.encode("utf-8") if isinstance(data, str) else data
        self._staged[target].write_bytes(raw)

    def commit(self) -> None:
        """Rename every staged file over its target, with the mode a plain write would give; the targets
        are counted in `COMMITTED` (what an interrupt after this says was written)."""
        with _signals_deferred():
            for target, tmp in self._staged.items():
                os.chmod(tmp, file_mode(target))
                os.replace(tmp, target)
                if self._counted:
                    COMMITTED.append(str(target))
            self._staged.clear()

    def discard(self) -> None:
        """Remove every staged file; the targets stay as they were."""
        with _signals_deferred():
            for tmp in self._staged.values():
                tmp.unlink(missing_ok=True)
            self._staged.clear()

    def __enter__(self) -> OutputFiles:
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()


def write_bytes(path: str | Path, data: bytes, name: str = "path", *, counted: bool = True) -> None:
    """Write one file whole: `path` is either the old file or the whole new one (`counted`: as
    `OutputFiles`)."""
    with OutputFiles(counted) as out:
        out.write(out.add(path, name), data)


def write_text(path: str | Path, text: str, name: str = "path") -> None:
    """Text version of `write_bytes` (UTF-8)."""
    write_bytes(path, text.encode("utf-8"), name)


def _plain(value: Any) -> Any:
    """JSON-ready data: numpy scalars and arrays as Python values, not-finite floats as None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):  # numpy scalar or array
        return _plain(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def strict_json(data: Any) -> str:
    """Strict JSON text (RFC 8259): infinite and undefined numbers become ``null``."""
    return json.dumps(_plain(data), indent=2, allow_nan=False)
