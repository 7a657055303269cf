"""Argument checks shared by the ``ship-landing`` subcommands.

Every bad value is reported in one line that names the flag and what it
allows; ``ship-landing`` prints it as ``ship-landing: error: ...`` and exits 2.
The same checks serve argparse (as ``type=``) and namespaces built in code
(:func:`check_int`), so the messages cannot drift apart.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, NoReturn

__all__ = [
    "EPISODES_MAX",
    "SEAS_MAX",
    "WORKERS_MAX",
    "CLIParser",
    "UsageError",
    "add_trust_flag",
    "check_env_id",
    "check_int",
    "check_output",
    "check_plot_folder",
    "check_unique",
    "int_in",
    "json_object",
    "plain_text",
    "prepare_output",
    "seconds",
    "trusting_agent_files",
]

EPISODES_MAX = 1_000_000
"""Largest ``--episodes`` (and ``--plot-episodes``)."""
WORKERS_MAX = 64
"""Largest ``--workers``: each worker is a process holding its own envs and torch."""
SEAS_MAX = 100_000
"""Largest ``--seas`` of ``ship-landing deck`` / ``demo``."""
EPISODE_SECONDS_MAX = 86_400.0
"""Largest ``--episode-seconds`` (the environments' own limit)."""


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(?:([^`<]*?)\s*<[^`>]*>|(~?)([^`]*))`")
_LITERAL = re.compile(r"``([^`]*)``|`([^`]*)`")


def _role_text(m: re.Match[str]) -> str:
    title, short, target = m.groups()
    if title is not None:  # :role:`title <target>`
        return str(title)
    return str(target.rsplit(".", 1)[-1] if short else target)  # ~a.b.C: C


def plain_text(text: str | None) -> str:
    """``text`` (a docstring) without its reStructuredText markup, for ``--help``:
    ``:class:`~a.B``` becomes ``B``, ``:func:`a.b``` ``a.b``, and ````x```` or
    ```x``` ``x``."""
    out = _ROLE.sub(_role_text, text or "")
    return _LITERAL.sub(lambda m: m.group(1) if m.group(1) is not None else m.group(2), out)


class UsageError(Exception):
    """A command-line error; its message is one line naming the flag."""


class CLIParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors raise :class:`UsageError` (the
    ``ship-landing`` entry point prints them in one line and returns 2)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see: {self.prog} --help)")


def check_int(flag: str, value: Any, lo: int, hi: int | None = None) -> int:
    """``value`` as an int in ``lo..hi`` (no upper bound for ``None``), else
    ``ValueError`` naming ``flag`` and the range: the package's one rule
    (:func:`ship_landing_env.validation.check_integer`)."""
    from ship_landing_env.validation import check_integer

    return check_integer(flag, value, lo, hi)


def check_unique(flag: str, values: Any, what: str = "value") -> None:
    """``ValueError`` naming ``flag`` and the value given more than once (a repeated
    ``--policy`` would run the same episodes twice)."""
    seen: set[Any] = set()
    for v in values or ():
        if v in seen:
            raise ValueError(f"{flag}: each {what} once; {v!r} is given twice")
        seen.add(v)


def check_env_id(flag: str, env_id: Any) -> str:
    """``env_id`` if it is a registered ShipLanding id, else ``ValueError`` naming
    ``flag``, the nearest ids and every id."""
    import ship_landing_env
    from ship_landing_env.validation import did_you_mean

    ids = ship_landing_env.ENV_IDS
    if env_id not in ids:
        hint = did_you_mean(env_id, ids)
        raise ValueError(
            f"{flag}: unknown {env_id!r}; {hint + ' ' if hint else ''}allowed: {', '.join(ids)}"
        )
    return str(env_id)


def int_in(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """An argparse ``type=`` accepting integers in ``lo..hi``."""

    def parse(text: str) -> int:
        from ship_landing_env.validation import integer_range_text

        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be {integer_range_text(lo, hi)}, got {text!r}"
            ) from None
        if value < lo or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"must be {integer_range_text(lo, hi)}, got {value}")
        return value

    parse.__name__ = "integer"
    return parse


def seconds(text: str) -> float:
    """An argparse ``type=`` for a simulated duration in ``(0, 86400]`` s."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (0.0 < value <= EPISODE_SECONDS_MAX):
        raise argparse.ArgumentTypeError(
            f"must be a number of seconds in (0, {EPISODE_SECONDS_MAX:.0f}], got {text!r}"
        )
    return value


def json_object(text: str) -> dict[str, Any]:
    """An argparse ``type=`` for a JSON object such as ``'{"episode_seconds": 60}'``."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise argparse.ArgumentTypeError(f"not valid JSON ({err}): {text!r}") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(
            f"must be a JSON object such as '{{\"episode_seconds\": 60}}', got {text!r}"
        )
    return value


def _probe(flag: str, folder: Path, target: Path) -> None:
    """Write and remove a temporary file in ``folder``, the way the output will be
    written (a temporary file beside it, then a rename): ``ValueError`` naming
    ``flag`` and ``target`` if the folder refuses it. ``os.access`` alone misses a
    read-only mount, ``/proc`` and a process running as root."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".ship-landing-probe-", suffix=".tmp", dir=folder)
    except OSError as err:
        raise ValueError(
            f"{flag}: cannot write {target}: cannot create a file in {folder} "
            f"({err.strerror or err})"
        ) from None
    os.close(fd)
    try:
        os.unlink(probe)
    except OSError:  # pragma: no cover - created but not removable: leave it
        pass


def check_output(flag: str, value: str | None, folder: bool = False) -> None:
    """Check, without leaving anything behind, that ``value`` can be written: as a
    file (or with ``folder``, as a folder), creating missing parent folders. An
    existing target must be a regular file (with ``folder``: a folder): a symbolic
    link, a FIFO, a device node or a socket is never replaced. The folder that
    will hold the file is probed by writing and removing a temporary file in it.
    Raises ``ValueError`` naming ``flag``; ``None`` or ``""`` (no output) passes."""
    from agents.jsontext import special_kind

    if not value:
        return
    path = Path(value)
    kind = "folder" if folder else "file"
    if os.path.lexists(path):
        special = special_kind(path)
        if folder:
            if not path.is_dir():
                what = "a file" if special is None else special
                raise ValueError(f"{flag}: {path} is {what}; give a {kind} path")
            _probe(flag, path, path)
            check_plot_folder(flag, path)
            return
        if special == "a symbolic link":
            raise ValueError(
                f"{flag}: {path} is a symbolic link; only a regular file is replaced, give "
                "the path of a regular file"
            )
        if special == "a folder":
            raise ValueError(f"{flag}: {path} is a folder; give a file path")
        if special is not None:
            raise ValueError(
                f"{flag}: {path} is {special}; only a regular file is replaced, give the path "
                "of a regular file"
            )
        if not os.access(path, os.W_OK):
            raise ValueError(f"{flag}: {path} is not writable")
        _probe(flag, path.parent, path)
        return
    ancestor = path.parent
    while not os.path.lexists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"{flag}: cannot create {path}: {ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ValueError(f"{flag}: cannot create {path}: {ancestor} is not writable")
    _probe(flag, ancestor, path)


def check_plot_folder(flag: str, folder: Path | str) -> None:
    """``ValueError`` naming ``flag`` if a ``.png`` in ``folder`` is not a regular
    file (a symbolic link, a FIFO, ...): the plots replace PNGs of their own names
    there, and only regular files are replaced."""
    from agents.jsontext import special_kind

    path = Path(folder)
    if not path.is_dir():
        return
    for entry in sorted(path.iterdir()):
        special = special_kind(entry)
        if entry.suffix.lower() == ".png" and special is not None:
            raise ValueError(
                f"{flag}: {entry} is {special}; the plots replace only regular files, remove "
                "it or give another folder"
            )


def prepare_output(flag: str, value: str | None, folder: bool = False) -> None:
    """Create the folders that ``value`` needs (itself too with ``folder``) and
    probe the one that will hold the output (:func:`check_output`); ``ValueError``
    naming ``flag`` if that fails."""
    if not value:
        return
    path = Path(value)
    where = path if folder else path.parent
    try:
        where.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"{flag}: cannot create {path}: {err.strerror or err}") from None
    check_output(flag, value, folder)


TRUST_HELP = (
    "load saved agents (model zips, their pickled statistics, ensemble members) that are "
    "not shipped with the package without the warning that they can run code; use it only "
    "for agents you trust"
)


def add_trust_flag(parser: argparse.ArgumentParser) -> None:
    """Add ``--trust-agent-files`` (:mod:`agents.policies.trust`) to a subcommand
    that loads saved agents."""
    parser.add_argument("--trust-agent-files", action="store_true", help=TRUST_HELP)


@contextlib.contextmanager
def trusting_agent_files(on: bool) -> Iterator[None]:
    """With ``on``: every agent file is trusted while the block runs, in this
    process and in the worker processes it starts (they inherit
    :data:`agents.policies.trust.TRUST_ENV`); the variable is restored after."""
    if not on:
        yield
        return
    from agents.policies.trust import TRUST_ENV

    before = os.environ.get(TRUST_ENV)
    os.environ[TRUST_ENV] = "1"
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(TRUST_ENV, None)
        else:
            os.environ[TRUST_ENV] = before
