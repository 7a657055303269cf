"""rl-zoo3 run folders read as a saved agent's record (:func:`zoo_metadata`).

An rl-zoo3 run ``RUN/ENV.zip`` keeps its hyperparameters in ``RUN/ENV/config.yml`` and
``args.yml``; :class:`~agents.policies.sb3.SB3Policy` reads them instead of a
``train.json`` sidecar. The YAML is read with a safe loader that knows only the two
Python tags rl-zoo3 writes, so reading the files runs no code; ``env_wrapper`` must name
one wrapper this package can replay on the raw env (:data:`ZOO_WRAPPERS`).
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import yaml

from agents.features.decisions import WRAPPERS
from agents.features.end_to_end import EndToEnd
from agents.features.pilot import PILOT_WRAPPERS

__all__ = ["ZOO_WRAPPERS", "zoo_metadata", "zoo_params_dir"]

_REPLAYABLE: dict[str, Any] = {
    **{name: cls for name, cls in WRAPPERS.items() if cls},
    "end_to_end": EndToEnd,
    **PILOT_WRAPPERS,
}
ZOO_WRAPPERS: dict[str, str] = {
    f"{c.__module__}.{c.__qualname__}": n for n, c in _REPLAYABLE.items()
}
"""rl-zoo3 ``env_wrapper`` entries that :class:`SB3Policy` can replay, by wrapper name."""

_ZOO_TRAINING_ONLY: frozenset[str] = frozenset(
    f"agents.training.curriculum.{name}" for name in ("SeaCurriculum", "StartCurriculum")
)
"""rl-zoo3 ``env_wrapper`` entries that only shape training (curricula): skipped on replay."""


def zoo_params_dir(zip_path: Path) -> Path | None:
    """rl-zoo3's folder of saved hyperparameters for a model zip of its run folder:
    ``ENV/`` beside ``ENV.zip`` (also for ``best_model.zip`` and checkpoints)."""
    own = zip_path.with_suffix("")
    if (own / "config.yml").is_file():
        return own
    dirs = [d for d in zip_path.parent.iterdir() if d.is_dir() and (d / "config.yml").is_file()]
    return dirs[0] if len(dirs) == 1 and (dirs[0] / "args.yml").is_file() else None


class _ZooLoader(yaml.SafeLoader):
    """Safe YAML plus the two Python tags rl-zoo3 writes (OrderedDict, tuple);
    any other Python tag stays an error, so reading the files runs no code."""


def _ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[Any, Any]:
    (pairs,) = loader.construct_sequence(node, deep=True)
    return {k: v for k, v in pairs}


def _tuple(loader: yaml.SafeLoader, node: yaml.Node) -> tuple[Any, ...]:
    return tuple(loader.construct_sequence(node, deep=True))


_ZooLoader.add_constructor(
    "tag:yaml.org,2002:python/object/apply:collections.OrderedDict", _ordered_dict
)
_ZooLoader.add_constructor("tag:yaml.org,2002:python/tuple", _tuple)


def _read_zoo_yaml(path: Path) -> dict[str, Any]:
    try:
        doc = yaml.load(path.read_text(), Loader=_ZooLoader)  # noqa: S506 (safe loader)
    except (yaml.YAMLError, ValueError, TypeError) as err:  # malformed OrderedDict too
        raise ValueError(f"policy: cannot read rl-zoo3's {path} ({err})") from None
    if not isinstance(doc, dict):
        raise ValueError(f"policy: rl-zoo3's {path} is not a mapping")
    return doc


def _zoo_name(item: Any) -> Any:
    """The wrapper name of one rl-zoo3 ``env_wrapper`` item (a name or ``{name: kwargs}``)."""
    return next(iter(item)) if isinstance(item, dict) and item else item


def _zoo_wrapper(entry: Any, where: Path) -> dict[str, Any]:
    """Map rl-zoo3's ``env_wrapper`` onto the sidecar keys (``wrapper``,
    ``decision_interval_s``, ``features``, ``flight``); the curricula of
    :mod:`agents.training.curriculum` only shape training and are skipped."""
    if entry is None:
        return {"wrapper": "none"}
    entries = entry if isinstance(entry, list) else [entry]
    entries = [e for e in entries if _zoo_name(e) not in _ZOO_TRAINING_ONLY]
    if not entries:
        return {"wrapper": "none"}
    allowed = ", ".join(ZOO_WRAPPERS)
    if len(entries) != 1:
        raise ValueError(
            f"policy: {where}: env_wrapper lists {len(entries)} wrappers; "
            f"only one of {allowed} can be replayed"
        )
    (item,) = entries
    name, kwargs = next(iter(item.items())) if isinstance(item, dict) else (item, None)
    if name not in ZOO_WRAPPERS:
        raise ValueError(
            f"policy: {where}: env_wrapper {name!r} cannot be replayed on the raw env; "
            f"allowed: {allowed}"
        )
    wrapper = ZOO_WRAPPERS[name]
    cls: Any = _REPLAYABLE[wrapper]
    params = {k: v for k, v in inspect.signature(cls).parameters.items() if k != "env"}
    kwargs = dict(kwargs or {})
    unknown = sorted(set(kwargs) - set(params))
    if unknown:
        raise ValueError(
            f"policy: {where}: {name} has no argument {', '.join(unknown)}; "
            f"allowed: {', '.join(params)}"
        )
    meta = {k: p.default for k, p in params.items() if p.default is not inspect.Parameter.empty}
    meta.update(kwargs)
    if meta.get("flight") is None:
        meta["flight"] = {}
    return {"wrapper": wrapper, **meta}


def zoo_metadata(params: Path) -> dict[str, Any]:
    """rl-zoo3's ``config.yml`` / ``args.yml`` as the sidecar's keys."""
    config = _read_zoo_yaml(params / "config.yml")
    args = _read_zoo_yaml(params / "args.yml") if (params / "args.yml").is_file() else {}
    where = params / "config.yml"
    for key in ("frame_stack", "vec_env_wrapper"):
        if config.get(key):
            raise ValueError(f"policy: {where}: {key} is not supported when replaying an agent")
    meta: dict[str, Any] = {
        "source": "rl-zoo3",
        "algo": str(args.get("algo", "ppo")),
        **_zoo_wrapper(config.get("env_wrapper"), where),
        "normalize": config.get("normalize", False),
        "env_kwargs": args.get("env_kwargs") or {},
        "seed": args.get("seed"),
    }
    if args.get("env"):
        meta["env_id"] = str(args["env"])
    if (params / "command.txt").is_file():
        meta["command"] = (params / "command.txt").read_text().strip()
    if meta["normalize"] and not (params / "vecnormalize.pkl").is_file():
        raise FileNotFoundError(
            f"policy: {where} says normalize but {params / 'vecnormalize.pkl'} is missing"
        )
    return meta
