"""``ship-landing list``: the registered ids with their spaces, the forecasters with
what they give, and the policies with the ids they suit.

The README's table of ids and spaces is :func:`ids_markdown`'s output
(``ship-landing list --markdown``); ``tests/docs/test_readme.py`` checks that the two agree,
so a change to an observation layout shows up as a failing test, not a stale README.

The seas section and the seas table of ``docs/environments.md`` (:func:`seas_markdown`)
come from the sea registry (:mod:`ship_landing_env.deck.registry`);
``tests/deck/test_sea_registry.py`` checks the table.
"""

from __future__ import annotations

import argparse
import warnings
from typing import Any

ENV_PREFIX = "ShipLanding/"

_TASKS = {
    "Landing": "fly the whole descent",
    "Timing": "decide when to commit",
}


def env_ids() -> list[str]:
    """Every registered ShipLanding id, in registration order."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the ids)

    return [k for k in gym.registry if k.startswith(ENV_PREFIX)]


def _action_text(space: Any) -> str:
    import gymnasium as gym

    if isinstance(space, gym.spaces.Discrete):
        names = ("hold", "commit", "wave off")[: int(space.n)]
        return f"`Discrete({space.n})`: " + ", ".join(f"{i} {n}" for i, n in enumerate(names))
    return f"`Box(-1, 1, {tuple(space.shape)})`: vx, vy, vz, yaw rate"


def _observation_text(layout: Any, size: int) -> str:
    from ship_landing_env.obs import BASE_SIZE

    parts = [f"{BASE_SIZE} state", f"{3 * layout.horizon} forecast"]
    if layout.spread:
        parts.append(f"{3 * layout.horizon} forecast std")
    if layout.timing:
        parts.append("2 descent phase")
    if layout.wind:
        parts.append("3 anemometer")
    return f"`Box({size},)`: " + " + ".join(parts)


def env_rows() -> list[tuple[str, str, str, str]]:
    """(id, task, action, observation) of every registered id, from a made env."""
    import gymnasium as gym

    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Gymnasium's note that a newer version exists
        for env_id in env_ids():
            env = gym.make(env_id)
            try:
                layout = env.unwrapped.layout  # type: ignore[attr-defined]
                size = int(env.observation_space.shape[0])  # type: ignore[index]
                kind = env_id[len(ENV_PREFIX) :].split("-")[0].replace("Irregular", "")
                rows.append(
                    (
                        env_id,
                        _TASKS[kind],
                        _action_text(env.action_space),
                        _observation_text(layout, size),
                    )
                )
            finally:
                env.close()
    return rows


def ids_markdown() -> str:
    """The README's table of the ids and their spaces."""
    lines = ["| id | task | action | observation (float32) |", "|---|---|---|---|"]
    lines += [f"| `{i}` | {t} | {a} | {o} |" for i, t, a, o in env_rows()]
    return "\n".join(lines)


def forecaster_rows() -> list[tuple[str, str]]:
    """(name, what it gives) of every forecaster :func:`predictors.load_forecaster` builds."""
    from predictors import forecaster_names, load_forecaster

    out = []
    for name in forecaster_names():
        f = load_forecaster(name)
        gives = "mean and spread" if hasattr(f, "predict_distribution") else "mean"
        out.append((name, f"{gives}, {f.window} samples of history at {f.dt:g} s"))
    out.append(("oracle", "the true future (evaluation only: forecaster='oracle' in gym.make)"))
    return out


def policy_rows() -> list[tuple[str, str]]:
    """(name, the ids it suits) of every policy name :func:`make_policy` accepts."""
    from agents.policies.registry import policy_names, resolve_policy_path
    from agents.policies.sb3 import policy_metadata

    out = []
    for name in policy_names():
        path = resolve_policy_path(name)
        if path is None:
            out.append((name, "every id (a scripted rule)"))
        else:
            trained = str(policy_metadata(path).get("env_id") or "")
            out.append((name, f"{trained} (trained there)" if trained else "any id"))
    return out


def _short(env_ids: tuple[str, ...]) -> str:
    return ", ".join(i.removeprefix(ENV_PREFIX) for i in env_ids)


def sea_rows() -> list[tuple[str, str, str, str]]:
    """(name, what it is, its ``sea_options`` keys, the ids it suits) of every
    registered sea."""
    from ship_landing_env.deck.registry import default_env_ids, preset_options, sea_entries

    out = []
    for e in sea_entries():
        drawn = "random per episode" if e.random else "the same every episode"
        suits = "suits the " + ", ".join(f"-{v}" for v in e.versions) + " ids"
        if defaults := default_env_ids(e.name):
            suits += f"; the sea of {_short(defaults)}"
        keys = f"sea_options: {', '.join(preset_options(e.name))}"
        out.append((e.name, f"{e.family}, {drawn}: {e.description}", keys, suits))
    return out


def seas_markdown() -> str:
    """The table of the seas in ``docs/environments.md``."""
    from ship_landing_env.deck.registry import default_env_ids, preset_options, sea_entries

    lines = [
        "| `sea` | family | drawn | `sea_options` keys | suits | the sea of | what it is |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in sea_entries():
        keys = ", ".join(f"`{k}`" for k in preset_options(e.name))
        suits = ", ".join(f"-{v}" for v in e.versions)
        drawn = "every reset" if e.random else "once"
        ids = _short(default_env_ids(e.name)) or "–"
        lines.append(
            f"| `{e.name}` | {e.family} | {drawn} | {keys} | {suits} | {ids} | {e.description} |"
        )
    return "\n".join(lines)


def run_list(args: argparse.Namespace) -> int:
    if args.markdown:
        print(ids_markdown())
        return 0
    width = max(len(i) for i in env_ids())
    print("Environment ids (gym.make):")
    for env_id, task, action, obs in env_rows():
        plain = f"{action}; observation {obs}".replace("`", "")
        print(f"  {env_id:<{width}}  {task}; {plain}")
    print("\nForecasters (gym.make(..., forecaster=NAME)):")
    for name, gives in forecaster_rows():
        print(f"  {name:<18} {gives}")
    print("\nPolicies (ship-landing evaluate --policy NAME):")
    for name, suits in policy_rows():
        print(f"  {name:<34} {suits}")
    print("\nSeas (gym.make(..., sea=NAME, sea_options={...}); ship-landing evaluate --sea NAME):")
    for name, *lines in sea_rows():
        print(f"  {name:<18} " + f"\n  {'':<18} ".join(lines))
    return 0


def add_list_parser(sub: Any) -> None:
    sp = sub.add_parser(
        "list",
        help="the environment ids with their spaces, the forecasters and the policies",
        description="List the registered environment ids with their action and observation "
        "spaces, the forecasters with what they give, and the policies with the ids they suit.",
    )
    sp.add_argument(
        "--markdown", action="store_true", help="print only the ids table, as in the README"
    )
    sp.set_defaults(func=run_list)
