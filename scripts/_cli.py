"""The scripts' one argument style, and the parser tests share with them.

Every script in ``scripts/`` and ``scripts/studies/`` reads the same way (CleanRL's): one
``@dataclass class Args`` with a docstring under each field, ``main(args: Args)``
that tests call with tiny budgets, and, at the end::

    if __name__ == "__main__":
        main(tyro.cli(Args))

tyro turns ``field_name`` into ``--field-name``, a bool into
``--field-name/--no-field-name``, a ``tuple[int, ...]`` into ``--field-name 1 2``,
and shows each field's docstring in ``--help``. Run a script from the repository
root as ``python -m scripts.NAME --help``, a study as ``python -m scripts.studies.NAME
--help``.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import tyro

__all__ = ["LandingEpisodes", "argv_of", "parse"]

T = TypeVar("T")


def parse(cls: type[T], argv: Sequence[str]) -> T:
    """``cls`` from command-line flags, exactly as the script's ``tyro.cli(Args)`` reads them."""
    return tyro.cli(cls, args=list(argv))


def argv_of(args: Any) -> list[str]:
    """Flags that give the dataclass ``args`` back through ``tyro.cli`` (only the
    fields that differ from the class's defaults): booleans as ``--flag`` or
    ``--no-flag``, dicts as JSON, tuples as one value each."""
    argv: list[str] = []
    default = type(args)()
    for f in dataclasses.fields(args):
        v, d = getattr(args, f.name), getattr(default, f.name)
        if v == d:
            continue
        flag = "--" + f.name.replace("_", "-")
        if isinstance(v, bool):
            argv.append(flag if v else "--no-" + f.name.replace("_", "-"))
        elif isinstance(v, dict):
            argv += [flag, json.dumps(v)]
        elif isinstance(v, tuple):
            argv += [flag, *map(str, v)]
        else:
            argv += [flag, str(v)]
    return argv


@dataclass
class LandingEpisodes:
    """The fields of a script that flies one policy over seeded Landing episodes."""

    policy: str = "forecast"
    """Policy name (scripted or shipped), SB3 zip path or run folder."""
    env_id: str = "ShipLanding/Landing-v1"
    """A Landing env id (the policy flies the whole episode)."""
    episodes: int = 20
    """Episodes, seeded seed, seed + 1, ... (1..100000)."""
    seed: int = 20000
    """First episode seed (keep clear of the reporting seeds' episodes)."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the field for a bad count, seed or a Timing id."""
        from ship_landing_env.validation import check_integer

        check_integer("episodes", self.episodes, 1, 100_000)
        check_integer("seed", self.seed, 0, 2**31 - 1)
        if "Timing" in self.env_id:
            raise ValueError(
                f"env_id: a Landing id (the policy flies the touchdown), got {self.env_id}"
            )
