"""Ensembles of saved end-to-end agents: one command from several agents' commands.

Agents trained alike from different seeds make different mistakes. Where each one's
errors are its own (a descent begun where its seed's data drew the hold/descend
boundary a little off), the command in the middle of the members' commands follows
the majority: with three members, the per-component median is a hold whenever two
of them hold. The mean instead softens a lone descent into a slower one, which the
next decisions can still call back. On the DAgger clones of Landing-v1 the mean
of five seeds did better on validation seas than the median (``docs/rl/README.md``,
"Five seeds of the DAgger clone, and their ensemble"), and the shipped
``e2e_bc_ensemble_landing_v1`` uses it.

An ensemble is a JSON *manifest*, ``NAME.ensemble.json``::

    {"members": ["runs/d1/model.zip", "runs/d1_s1/model.zip", "runs/d1_s2/model.zip"],
     "combine": "median", "env_id": "ShipLanding/Landing-v1"}

* ``members``: two to :data:`~agents.policies.trust.ENSEMBLE_MEMBERS_MAX` (64)
  saved agents: ``.zip`` paths or run folders relative to the manifest's folder
  (beside it or below it: an absolute path or a ``..`` component is refused, and
  nothing is looked up in the current folder), or shipped policy names; each loaded by
  :class:`~agents.policies.sb3.SB3Policy` with its own VecNormalize statistics and
  sidecar. All must be ``end_to_end`` agents with the same decision rate, so their
  held commands change at the same control steps.
* ``combine``: ``"median"`` (default) or ``"mean"``, per command component.
* ``env_id`` (optional): the env the members were trained on. It is read from the
  members' own sidecars, which must agree (``ship-landing evaluate`` runs the
  ensemble there only); a manifest that states it must state the same. Any other
  key is a record for people.

``ship-landing evaluate --policy PATH.ensemble.json`` loads one, as does a shipped
name whose manifest is in ``assets/policies``. The manifest is plain JSON, but its
members are model zips and pickles, which can run code when loaded: members that
are not shipped are loaded after an
:class:`~agents.policies.trust.UntrustedFileWarning` (``trusted=True`` silences it;
:mod:`agents.policies.trust`).
"""

from __future__ import annotations

import json
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts
from agents.policies.registry import ENSEMBLE_SUFFIX, resolve_policy_path
from agents.policies.trust import ENSEMBLE_MEMBERS_MAX

__all__ = [
    "COMBINES",
    "ENSEMBLE_MEMBERS_MAX",
    "ENSEMBLE_SUFFIX",
    "EnsemblePolicy",
    "ensemble_metadata",
    "is_manifest",
    "member_paths",
    "read_manifest",
]

COMBINES: tuple[str, ...] = ("median", "mean")
"""Ways to combine the members' commands (per component)."""


def is_manifest(path: Path | str) -> bool:
    """Whether ``path`` names an ensemble manifest (``NAME.ensemble.json``)."""
    return Path(path).name.endswith(ENSEMBLE_SUFFIX)


def read_manifest(path: Path) -> dict[str, Any]:
    """The manifest at ``path``, checked: ``ValueError`` naming the field otherwise."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"ensemble {path}: cannot read the manifest ({err})") from None
    if not isinstance(data, dict):
        raise ValueError(f"ensemble {path}: the manifest must be a JSON object")
    members = data.get("members")
    if (
        not isinstance(members, list)
        or len(members) < 2
        or not all(isinstance(m, str) and m for m in members)
    ):
        shown = members if not isinstance(members, list) or len(members) < 8 else "[...]"
        raise ValueError(
            f"ensemble {path}: members must be a list of two or more agent paths or names, "
            f"got {shown!r}"
        )
    if len(members) > ENSEMBLE_MEMBERS_MAX:
        raise ValueError(
            f"ensemble {path}: members lists {len(members)} agents, more than the limit of "
            f"{ENSEMBLE_MEMBERS_MAX}"
        )
    for m in members:
        _check_member_path(path, m)
    combine = data.get("combine", "median")
    if combine not in COMBINES:
        raise ValueError(
            f"ensemble {path}: combine must be one of {', '.join(COMBINES)}, got {combine!r}"
        )
    env_id = data.get("env_id")
    if env_id is not None and not isinstance(env_id, str):
        raise ValueError(f"ensemble {path}: env_id must be a string, got {env_id!r}")
    return data


def _check_member_path(path: Path, member: str) -> None:
    """``ValueError`` naming the manifest and the member unless ``member`` is a path
    relative to the manifest's folder without ``..`` (or a name)."""
    for pure in (PurePosixPath(member), PureWindowsPath(member)):
        if pure.is_absolute() or pure.anchor:
            raise ValueError(
                f"ensemble {path}: member {member!r} is an absolute path; members are paths "
                "relative to the manifest's folder, or shipped names"
            )
        if ".." in pure.parts:
            raise ValueError(
                f"ensemble {path}: member {member!r} leaves the manifest's folder (..); "
                "members are paths relative to the manifest's folder, or shipped names"
            )


def _member_target(path: Path, member: str) -> Path | None:
    """A member's file or folder beside the manifest, or its shipped (or
    registered) name's entry; never a path looked up in the current folder."""
    from agents.policies.registry import policy_names, shipped_policy_names

    candidate = Path(path).parent / member
    if candidate.exists():
        return resolve_policy_path(str(candidate))
    if member in policy_names():
        return resolve_policy_path(member)
    shipped = ", ".join(shipped_policy_names())
    raise ValueError(
        f"ensemble {path}: member {member!r} is neither a file beside the manifest "
        f"({candidate} does not exist) nor a shipped agent ({shipped})"
    )


def _member_zips(path: Path, members: list[str]) -> list[Path]:
    """The ``.zip`` files of a manifest's ``members`` (names and relative paths resolved)."""
    out: list[Path] = []
    for m in members:
        zip_path = _member_target(path, m)
        if zip_path is None or is_manifest(zip_path):
            raise ValueError(
                f"ensemble {path}: member {m!r} must be a saved agent, not a scripted rule "
                "or another ensemble"
            )
        out.append(zip_path)
    return out


def member_paths(path: Path) -> list[Path]:
    """The members' ``.zip`` files (names and relative paths resolved)."""
    return _member_zips(path, read_manifest(path)["members"])


def _common_env(path: Path, data: dict[str, Any], metas: list[dict[str, Any]]) -> str | None:
    """The env the members were trained on (their sidecars' ``env_id``), which the
    manifest's own ``env_id``, if it gives one, must match."""
    envs = {m.get("env_id") or None for m in metas}
    if len(envs) != 1:
        raise ValueError(
            f"ensemble {path}: members were trained on different envs "
            f"({', '.join(sorted(str(e) for e in envs))}); combine agents of one env"
        )
    env = envs.pop()
    stated = data.get("env_id")
    if stated is not None and stated != env:
        raise ValueError(
            f"ensemble {path}: env_id is {stated!r}, but its members were trained on {env!r}"
        )
    return env


def ensemble_metadata(path: Path) -> dict[str, Any]:
    """The manifest, with ``env_id`` taken from the members' own records."""
    from agents.policies.sb3 import zip_metadata

    data = read_manifest(path)
    metas = [zip_metadata(z) for z in _member_zips(path, data["members"])]
    return data | {"env_id": _common_env(path, data, metas)}


class EnsemblePolicy:
    """Saved end-to-end agents flown as one: each member is queried as it would be
    alone (its decision rate, its statistics) and the command flown is the
    per-component median (or mean) of their held commands."""

    def __init__(self, path: Path, facts: EnvFacts, trusted: bool = False) -> None:
        from agents.policies.sb3 import SB3Policy

        data = read_manifest(path)
        self.path, self.facts, self.combine = Path(path), facts, str(data.get("combine", "median"))
        zips = _member_zips(path, data["members"])
        self.members = [SB3Policy(p, facts, trusted=trusted) for p in zips]
        for m in self.members:
            if not m.end_to_end:
                raise ValueError(
                    f"ensemble {path}: member {m.path.name} is not an end_to_end agent; "
                    "only agents that fly the velocity command can be combined"
                )
        rates = {m.steps_per_decision for m in self.members}
        if len(rates) != 1:
            raise ValueError(
                f"ensemble {path}: members decide every {sorted(rates)} control steps; "
                "they must share one decision rate"
            )
        self.env_id = _common_env(self.path, data, [m.meta for m in self.members])

    def __repr__(self) -> str:
        return f"EnsemblePolicy({self.path.name!r}, {len(self.members)} members, {self.combine})"

    def reset(self) -> None:
        for m in self.members:
            m.reset()

    def predict(
        self,
        observation: NDArray[np.floating] | Any,
        state: tuple[NDArray[Any], ...] | None = None,
        episode_start: NDArray[np.bool_] | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], tuple[NDArray[Any], ...] | None]:
        acts = np.stack(
            [m.predict(observation, None, episode_start, deterministic)[0] for m in self.members]
        )
        out = np.median(acts, axis=0) if self.combine == "median" else acts.mean(axis=0)
        return out.astype(np.float32), state
