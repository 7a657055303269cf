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


def check_output(flag: str, value: str | None, folder: bool = False) -> None:
    """Check, without creating anything, that ``value`` can be written: as a file
    (or with ``folder``, as a folder), creating missing parent folders. Raises
    ``ValueError`` naming ``flag``; ``None`` or ``""`` (no output) passes."""
    if not value:
        return
    path = Path(value)
    kind = "folder" if folder else "file"
    if path.exists():
        if path.is_dir() != folder:
            what = "a folder" if path.is_dir() else "a file"
            raise ValueError(f"{flag}: {path} is {what}; give a {kind} path")
        if not os.access(path, os.W_OK):
            raise ValueError(f"{flag}: {path} is not writable")
        return
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"{flag}: cannot create {path}: {ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ValueError(f"{flag}: cannot create {path}: {ancestor} is not writable")


def prepare_output(flag: str, value: str | None, folder: bool = False) -> None:
    """Create the folders that ``value`` needs (itself too with ``folder``);
    ``ValueError`` naming ``flag`` if that fails."""
    if not value:
        return
    path = Path(value)
    try:
        (path if folder else path.parent).mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"{flag}: cannot create {path}: {err.strerror or err}") from None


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
