"""The policy registry: one table of every policy by name.

Each :class:`PolicyEntry` holds the name, the builder (``build(env) -> Policy``,
a callable or a ``"module:function"`` path imported on first use), the family
(``"scripted"``, ``"sb3"``, ``"ensemble"``, or a new one), a one-line
description, the env ids it suits (none: every id) and the keyword arguments the
evaluators give ``gym.make`` for it (``oracle`` flies on ``forecaster="oracle"``).

Two kinds of entries:

* registered ones, in code: the scripted rules (:mod:`~agents.policies.scripted`)
  at the end of this module, and any :func:`register_policy` adds. A new policy
  family is its own module plus one call::

      register_policy("my_rule", "my_package.my_rule:build", family="my_family",
                      description="what it does, in one line",
                      suits=("ShipLanding/Timing-v2",))

* shipped ones, the files in ``assets/policies``: SB3 ``NAME.zip`` agents
  (:mod:`~agents.policies.sb3`) and ensemble manifests ``NAME.ensemble.json``
  (:mod:`~agents.policies.ensemble`), read from the folder each time (the file
  families of :data:`FILE_FAMILIES`). They suit the id they were trained on.

:func:`make_policy` builds any of them, or a saved agent by path.
``ship-landing list``, ``ship-landing evaluate``'s and ``envelope``'s help and
errors come from this table; ``tests/docs/test_registry_lists.py`` checks the
names the README and ``docs/agents.md`` list against it.

A registration lives in the process that made it. The worker processes of an
evaluation with ``--workers N`` (N > 1) are spawned: they import the package and
re-import the main script, not what ran under its ``if __name__ == "__main__":``.
So register at the top level of the script (or of a module it imports), or
evaluate with ``--workers 1``; a worker that does not know a name says so in one
line (``policy: unknown name ...``).

This module imports none of the saved-agent modules: they are named by path in
:data:`FILE_FAMILIES` and imported when an agent is loaded, so
:mod:`~agents.policies.ensemble` and :mod:`~agents.policies.sb3` can use the
registry without an import circle.

Whatever :func:`make_policy` returns satisfies :class:`Policy`: SB3's
``predict(observation, state, episode_start, deterministic)`` plus ``reset()``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts, env_facts
from agents.policies.scripted import ScriptedPolicy
from predictors.base import TruthForecaster
from ship_landing_env.validation import did_you_mean

if TYPE_CHECKING:
    from agents.policies.sb3 import SB3Policy

__all__ = [
    "ENSEMBLE_SUFFIX",
    "FILE_FAMILIES",
    "FileFamily",
    "Policy",
    "PolicyEntry",
    "SB3Policy",
    "file_family",
    "make_policy",
    "needs_oracle_forecast",
    "policy_entries",
    "policy_entry",
    "policy_env_ids",
    "policy_env_kwargs",
    "policy_metadata",
    "policy_names",
    "register_policy",
    "resolve_policy_path",
    "shipped_policy_names",
    "unregister_policy",
]


@runtime_checkable
class Policy(Protocol):
    """What every landing policy of this package is: SB3's ``PolicyPredictor``
    (``stable_baselines3.common.type_aliases``) plus ``reset()``, which clears
    any per-episode decision state before a new batch of episodes."""

    def predict(
        self,
        observation: NDArray[np.floating] | Any,
        state: tuple[NDArray[Any], ...] | None = None,
        episode_start: NDArray[np.bool_] | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], tuple[NDArray[Any], ...] | None]: ...

    def reset(self) -> None: ...


def __getattr__(name: str) -> Any:
    if name == "SB3Policy":  # imported on first use: it needs stable-baselines3
        return _import("agents.policies.sb3:SB3Policy")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _import(path: str) -> Any:
    """The object a ``"module:attribute"`` path names, importing the module."""
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr)


Builder = Callable[[Any], Policy]
"""``build(env) -> Policy``: a policy for one (possibly wrapped) ShipLanding env."""


@dataclass(frozen=True)
class PolicyEntry:
    """One policy of the registry (module docstring)."""

    name: str
    family: str
    """``"scripted"``, ``"sb3"``, ``"ensemble"`` or the family a registration names."""
    build: Builder | str
    """``build(env) -> Policy``, or its ``"module:function"`` path."""
    description: str
    suits: tuple[str, ...] = ()
    """The env ids it flies on; empty: every id."""
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    """Keyword arguments the evaluators pass to ``gym.make`` for it."""
    path: Path | None = None
    """The file of a shipped agent (``None`` for a policy written in code)."""

    @property
    def builder(self) -> Builder:
        """The builder, imported now if the entry names it by path."""
        built: Builder = _import(self.build) if isinstance(self.build, str) else self.build
        return built

    def suits_text(self) -> str:
        """The ids it suits, in words (``ship-landing list``)."""
        if not self.suits:
            return "every id"
        ids = ", ".join(self.suits)
        return f"{ids} (trained there)" if self.path is not None else ids


@dataclass(frozen=True)
class FileFamily:
    """A kind of saved policy file: how its name ends, the class that loads it
    (``load(path, facts, trusted=False) -> Policy``) and the function that reads its training
    record (``metadata(path) -> dict``, with ``env_id``), both by path."""

    family: str
    suffix: str
    load: str
    metadata: str
    description: str


ENSEMBLE_SUFFIX = ".ensemble.json"
"""How an ensemble manifest's file name ends (:mod:`agents.policies.ensemble`)."""

FILE_FAMILIES: tuple[FileFamily, ...] = (
    FileFamily(
        "ensemble",
        ENSEMBLE_SUFFIX,
        "agents.policies.ensemble:EnsemblePolicy",
        "agents.policies.ensemble:ensemble_metadata",
        "shipped ensemble of saved end-to-end agents",
    ),
    FileFamily(
        "sb3",
        ".zip",
        "agents.policies.sb3:SB3Policy",
        "agents.policies.sb3:zip_metadata",
        "shipped SB3 agent",
    ),
)
"""The saved-policy files :func:`make_policy` loads, by how their names end."""
_RUN_FOLDER = "agents.policies.sb3:saved_agent_zip"
"""The function that finds the model zip of a run folder."""

_ENTRIES: dict[str, PolicyEntry] = {}


def register_policy(
    name: str,
    build: Builder | str,
    *,
    family: str,
    description: str,
    suits: tuple[str, ...] | list[str] = (),
    env_kwargs: Mapping[str, Any] | None = None,
    replace: bool = False,
) -> PolicyEntry:
    """Add a policy written in code to the table (see :class:`PolicyEntry`) and
    return its entry. ``ValueError`` if the name is taken (unless ``replace``; a
    shipped agent's name is never replaced), is not letters, digits, ``_`` and
    ``-``, or the description or family is empty."""
    if (
        not isinstance(name, str)
        or not name
        or not name.replace("_", "").replace("-", "").isalnum()
    ):
        raise ValueError(f"name: a policy name is letters, digits, _ and -, got {name!r}")
    if (name in _ENTRIES and not replace) or name in _shipped_files():
        raise ValueError(f"name: policy {name!r} is already registered")
    if isinstance(build, str) and ":" not in build:
        raise ValueError(f"build: expected a callable or 'module:function', got {build!r}")
    if not isinstance(build, str) and not callable(build):
        raise ValueError(f"build: expected a callable or 'module:function', got {build!r}")
    for label, text in (("family", family), ("description", description)):
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{label}: policy {name!r} needs one")
    ids = tuple(suits)
    if not all(isinstance(i, str) and i for i in ids):
        raise ValueError(f"suits: env ids (strings), got {suits!r}")
    entry = PolicyEntry(
        name,
        family.strip(),
        build,
        description.strip(),
        ids,
        MappingProxyType(dict(env_kwargs or {})),
    )
    _ENTRIES[name] = entry
    return entry


def unregister_policy(name: str) -> PolicyEntry:
    """Take a registered policy out of the table and return its entry (``KeyError``
    if it is not registered; shipped agents are files, not registrations)."""
    return _ENTRIES.pop(name)


def file_family(path: Path | str) -> FileFamily | None:
    """The family of a saved policy file, by how its name ends (``None``: none)."""
    name = Path(path).name
    return next((f for f in FILE_FAMILIES if name.endswith(f.suffix)), None)


def _shipped_files() -> dict[str, Path]:
    """Shipped policy name → its file in ``assets/policies`` (every file family)."""
    root = resources.files("assets.policies")
    out: dict[str, Path] = {}
    for p in root.iterdir():
        family = file_family(p.name)
        if family is not None:
            out[p.name.removesuffix(family.suffix)] = Path(str(p))
    return out


def shipped_policy_names() -> tuple[str, ...]:
    """Names of the SB3 policies (and ensembles of them) shipped in ``assets/policies``."""
    return tuple(sorted(_shipped_files()))


def policy_names() -> tuple[str, ...]:
    """Every name :func:`make_policy` accepts (besides paths): the registered
    policies in registration order (the scripted rules first), then the shipped ones."""
    return (*_ENTRIES, *shipped_policy_names())


def policy_metadata(path: Path | str) -> dict[str, Any]:
    """The training record of a saved policy file (its family's ``metadata``):
    ``env_id`` and, for an SB3 agent, how it was trained (see
    :class:`~agents.policies.sb3.SB3Policy`); ``{}`` if it has none."""
    family = file_family(path) or FILE_FAMILIES[-1]  # any other file: an SB3 zip
    meta: dict[str, Any] = _import(family.metadata)(Path(path))
    return meta


def _shipped_entry(name: str, path: Path) -> PolicyEntry:
    family = file_family(path)
    assert family is not None
    meta = policy_metadata(path)
    trained = str(meta.get("env_id") or "")
    return PolicyEntry(
        name,
        family.family,
        _saved(path),
        f"{family.description} (assets/policies/{path.name})",
        (trained,) if trained else (),
        env_kwargs=run_time_env_kwargs(meta, str(path)),
        path=path,
    )


RUN_TIME_KEYS = ("forecaster", "forecast_spread")
"""The ``gym.make`` keywords a saved agent may need at run time (what its observation
holds); its training record lists them under ``run_time_env_kwargs``."""


def run_time_env_kwargs(meta: Mapping[str, Any], where: str) -> dict[str, Any]:
    """A saved agent's ``run_time_env_kwargs`` (``{}`` without): the observation it was
    trained on, which the evaluators build the env with. ``ValueError`` naming
    ``where`` for a key outside :data:`RUN_TIME_KEYS` (reward shaping is training's)."""
    kw = meta.get("run_time_env_kwargs") or {}
    if not isinstance(kw, Mapping) or any(k not in RUN_TIME_KEYS for k in kw):
        raise ValueError(
            f"{where}: run_time_env_kwargs must be an object with keys among "
            f"{', '.join(RUN_TIME_KEYS)}, got {kw!r}"
        )
    return dict(kw)


def _unknown(field_name: str, name: str) -> ValueError:
    hint = did_you_mean(name, policy_names())
    return ValueError(
        f"{field_name}: unknown name {name!r}; {hint + ' ' if hint else ''}"
        f"allowed: {', '.join(policy_names())} or a path to an SB3 .zip or run folder"
    )


def policy_entry(name: str, field_name: str = "policy") -> PolicyEntry:
    """The entry of a registered or shipped name; ``ValueError`` naming
    ``field_name`` and the nearest names otherwise."""
    if name in _ENTRIES:
        return _ENTRIES[name]
    shipped = _shipped_files()
    if name in shipped:
        return _shipped_entry(name, shipped[name])
    raise _unknown(field_name, name)


def policy_entries(shipped: bool = True) -> tuple[PolicyEntry, ...]:
    """Every entry, registered first (in registration order), then shipped (by name;
    each reads its file's training record); ``shipped=False``: the registered only."""
    files = _shipped_files() if shipped else {}
    return (*_ENTRIES.values(), *(_shipped_entry(n, files[n]) for n in sorted(files)))


def resolve_policy_path(name_or_path: str, field: str = "policy") -> Path | None:
    """``None`` for a registered name (a scripted rule or another policy written in
    code); the ``.zip`` (or ensemble manifest, ``NAME.ensemble.json``) of a
    shipped name, of a path to one, or of a run folder (rl-zoo3's
    ``logs/ppo/ENV_1`` or ``scripts/train_agent.py``'s ``--out``;
    :func:`agents.policies.sb3.saved_agent_zip`).

    Raises ``ValueError`` for an unknown name (with the nearest names),
    ``FileNotFoundError`` for a missing file or a folder without a model; both
    messages start with ``field`` (``"--policy"`` on the command line)."""
    if name_or_path in _ENTRIES:
        return None
    shipped = _shipped_files()
    if name_or_path in shipped:
        return shipped[name_or_path]
    p = Path(name_or_path)
    looks_like_path = name_or_path.endswith(".zip") or "/" in name_or_path or p.exists()
    if not looks_like_path:
        raise _unknown(field, name_or_path)
    if p.is_dir():
        zip_path: Path = _import(_RUN_FOLDER)(p)
        return zip_path
    if not p.is_file():
        raise FileNotFoundError(f"{field}: no such file: {p}")
    return p


def policy_env_ids(name_or_path: str, field: str = "policy") -> tuple[str, ...]:
    """The env ids a policy flies on (empty: every id): a registered policy's
    ``suits``, the id a saved agent was trained on (its training record's
    ``env_id``; empty if it has none). Errors as :func:`resolve_policy_path`."""
    if name_or_path in _ENTRIES:
        return _ENTRIES[name_or_path].suits
    path = resolve_policy_path(name_or_path, field)
    assert path is not None
    trained = str(policy_metadata(path).get("env_id") or "")
    return (trained,) if trained else ()


def policy_env_kwargs(name_or_path: str) -> dict[str, Any]:
    """The keyword arguments the evaluators pass to ``gym.make`` for a policy
    (``{"forecaster": "oracle"}`` for ``oracle``; a saved agent's
    ``run_time_env_kwargs``, :func:`run_time_env_kwargs`; ``{}`` otherwise)."""
    entry = _ENTRIES.get(name_or_path)
    if entry is not None:
        return dict(entry.env_kwargs)
    try:
        path = resolve_policy_path(name_or_path)
    except (ValueError, FileNotFoundError):
        return {}  # the evaluator's own check names the bad --policy
    return run_time_env_kwargs(policy_metadata(path), str(path)) if path is not None else {}


def needs_oracle_forecast(name: str) -> bool:
    """Whether the policy is evaluated on the env built with ``forecaster="oracle"``."""
    return policy_env_kwargs(name).get("forecaster") == "oracle"


def make_policy(name_or_path: str, env: Any, trusted: bool = False) -> Policy:
    """A policy for ``env`` by registered name (the scripted rules ``naive``,
    ``reactive``, ``forecast``, ``oracle`` and any :func:`register_policy` added),
    shipped SB3 name (``ppo_timing``, ``ppo_landing``, ...), ``.zip`` path, ensemble
    manifest (:mod:`agents.policies.ensemble`) or run folder
    (:func:`resolve_policy_path`). Saved agents unpickle entries of their model
    zip and their VecNormalize statistics, which can run code: load only agents
    you trust. A saved agent that is not shipped is loaded after an
    :class:`~agents.policies.trust.UntrustedFileWarning`; ``trusted=True``
    silences it (:mod:`agents.policies.trust`).

    ``oracle`` needs the env built with ``forecaster="oracle"`` (the evaluator
    does that); it raises ``ValueError`` otherwise."""
    entry = _ENTRIES.get(name_or_path)
    if entry is not None:
        return entry.builder(env)
    facts = env_facts(env)  # first: a wrong env is the error, whatever the name
    path = resolve_policy_path(name_or_path)
    assert path is not None
    return _load(path, facts, trusted)


def _load(path: Path, facts: EnvFacts, trusted: bool = False) -> Policy:
    """The saved policy in ``path``, loaded by its file family's ``load``
    (``load(path, facts, trusted=...)``)."""
    family = file_family(path) or FILE_FAMILIES[-1]  # any other file: an SB3 zip
    policy: Policy = _import(family.load)(path, facts, trusted=trusted)
    return policy


def _saved(path: Path) -> Builder:
    """The builder of the saved policy in ``path`` (a shipped entry's)."""

    def build(env: Any) -> Policy:
        return _load(path, env_facts(env))

    return build


def _scripted(rule: str) -> Builder:
    """The builder of a scripted rule."""

    def build(env: Any) -> Policy:
        return ScriptedPolicy(rule, env_facts(env))

    build.__name__ = build.__qualname__ = f"build_{rule}"
    return build


def _oracle(env: Any) -> Policy:
    """The ``oracle`` rule; its env must have been built with ``forecaster="oracle"``."""
    facts = env_facts(env)
    if not isinstance(env.unwrapped.forecaster, TruthForecaster):
        raise ValueError('oracle: build the env with forecaster="oracle"')
    return ScriptedPolicy("oracle", facts)


# The scripted rules (agents.policies.scripted.RULES), in its order.
register_policy(
    "naive",
    _scripted("naive"),
    family="scripted",
    description="descend at once (on the -v1 Landing ids at a constant rate over the sea, "
    "as a plain autoland does)",
)
register_policy(
    "reactive", _scripted("reactive"), family="scripted",
    description="descend when the measured deck is at rest now",
)  # fmt: skip
register_policy(
    "forecast",
    _scripted("forecast"),
    family="scripted",
    description="descend when the forecast has the deck at rest at touchdown and through "
    "the securing time",
)
register_policy(
    "oracle",
    _oracle,
    family="scripted",
    description="the forecast rule on the true future motion (evaluation only)",
    env_kwargs={"forecaster": "oracle"},
)
register_policy(
    "lpd",
    _scripted("lpd"),
    family="scripted",
    description="the classical quiescent-period baseline: descend when the Energy Index of "
    "the measured deck motion is low (no forecast)",
)
for _name, _rule, _forecaster, _text in (
    ("window", "window", "ar_long", "descend when the landing-window probability of "
     "ar_long's forecast distribution clears its threshold (no margin table)"),
    ("window_margin", "window_margin", "ar_long", "the window rule with the touchdown's "
     "window widened for error in the predicted touchdown time"),
    ("window_confirm", "window_confirm", "ar_long", "the window rule committing at a lower "
     "probability and confirming at its own threshold in the descent's last seconds"),
    ("window_20min", "window", "ar_long_20min", "the window rule on ar_long_20min's "
     "forecast (20 minutes of history)"),
):  # fmt: skip
    register_policy(
        _name, _scripted(_rule), family="scripted", description=_text,
        env_kwargs={"forecaster": _forecaster, "forecast_spread": True},
    )  # fmt: skip
