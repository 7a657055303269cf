"""JSON text of a result file, and how every result file is written.

:func:`json_text`: indented while it is small, compact once it is large. Results
with per-episode records run to hundreds of kilobytes, most of it the
indentation; those are written on one line (``separators=(",", ":")``), which
``json.load`` reads back to the same object, and the small summaries keep the
readable indented form.

:func:`write_text_replacing`: the one way a result file (``--json``,
``--markdown``, an envelope's checkpoint) is written: to a temporary file beside
the target, then renamed over it, so a reader never sees half a file. Only a
regular file is ever replaced: a symbolic link, a FIFO, a device node or a folder
at the target path is refused (:func:`check_replaceable`), and the temporary file
is removed on every way out (an exception, Ctrl-C, SIGTERM turned into an
exception by ``ship-landing``).
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any

__all__ = [
    "COMPACT_ABOVE",
    "NotReplaceable",
    "check_replaceable",
    "json_text",
    "special_kind",
    "write_text_replacing",
]

COMPACT_ABOVE = 50_000
"""Indented text longer than this many characters is written compactly instead."""


def json_text(obj: Any, *, indent: int = 2) -> str:
    """``obj`` as JSON text ending in a newline: indented by ``indent``, or compact
    when the indented text would be longer than :data:`COMPACT_ABOVE`."""
    text = json.dumps(obj, indent=indent)
    if len(text) > COMPACT_ABOVE:
        text = json.dumps(obj, separators=(",", ":"))
    return text + "\n"


class NotReplaceable(OSError):
    """The target of a write is not a regular file (it is left as it is)."""


def special_kind(path: Path | str) -> str | None:
    """What stands at ``path`` if it is not a regular file and must not be
    replaced: ``"a symbolic link"``, ``"a folder"``, ``"a FIFO"``, ``"a device
    node"``, ``"a socket"``; None for a regular file or nothing at all."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device node"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"  # pragma: no cover - another kind of file


def check_replaceable(path: Path | str) -> None:
    """:class:`NotReplaceable` (an ``OSError`` naming ``path``) unless ``path`` is
    a regular file or does not exist."""
    kind = special_kind(path)
    if kind is not None:
        raise NotReplaceable(
            0, f"{kind} is there; only a regular file is replaced (give another path)", str(path)
        )


def _new_file_mode(path: Path) -> int:
    """The mode the written file gets: the replaced file's, or what ``open`` would
    give a new file (0666 less the umask)."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        umask = os.umask(0o022)
        os.umask(umask)
        return 0o666 & ~umask


def write_text_replacing(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and
    a rename; the folder is created if missing. ``path`` must be a regular file or
    absent (:func:`check_replaceable`); the temporary file never outlives the call."""
    path = Path(path)
    check_replaceable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _new_file_mode(path))  # mkstemp's 0600 would stick after the rename
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        check_replaceable(path)  # again: something may have appeared meanwhile
        os.replace(tmp, path)
    finally:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
    return path
