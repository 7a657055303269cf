"""``ship-landing list``: the registered ids with their spaces, the forecasters with
what they give (:mod:`predictors.registry`), and the policies with their family and
the ids they suit (:mod:`agents.policies.registry`).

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


def default_forecasters() -> dict[str, str]:
    """Env id → the name of the forecaster it is built with by default: its
    registered ``forecaster`` keyword, else the environments' default
    (``ship_landing_env.envs.config.DEFAULT_FORECASTER``)."""
    import gymnasium as gym

    from ship_landing_env.envs.config import DEFAULT_FORECASTER

    out = {}
    for env_id in env_ids():
        name = gym.spec(env_id).kwargs.get("forecaster", DEFAULT_FORECASTER)
        if isinstance(name, str):
            out[env_id] = name
    return out


def forecaster_rows() -> list[tuple[str, str, str]]:
    """(name, what it gives, description) of every forecaster of
    :mod:`predictors.registry`, the ones :func:`predictors.load_forecaster` builds
    first (each is built, to read its history), then the oracle; with the ids
    that use it by default."""
    from predictors.registry import forecaster_entries, load_forecaster

    defaults = default_forecasters()
    out = []
    for entry in forecaster_entries(privileged=True):
        gives = entry.gives(history=entry.privileged)
        if not entry.privileged:
            f = load_forecaster(entry.name)
            gives += f", {f.window * f.dt:g} s of history ({f.window} samples at {f.dt:g} s)"
        ids = [i.removeprefix(ENV_PREFIX) for i, n in defaults.items() if n == entry.name]
        if ids:
            gives += f"; default of {', '.join(ids)}"
        out.append((entry.name, gives, entry.description))
    return out


def policy_rows() -> list[tuple[str, str, str, str]]:
    """(name, family, the ids it suits, description) of every policy of
    :mod:`agents.policies.registry` (the names :func:`make_policy` accepts)."""
    from agents.policies.registry import policy_entries

    return [(e.name, e.family, e.suits_text(), e.description) for e in policy_entries()]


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
    for name, gives, description in forecaster_rows():
        print(f"  {name:<18} {gives}")
        print(f"  {'':<18} {description}")
    print(
        "\nPolicies (ship-landing evaluate --policy NAME), with their family and the ids they suit:"
    )
    rows = policy_rows()
    name_w = max(len(r[0]) for r in rows)
    family_w = max(len(r[1]) for r in rows)
    for name, family, suits, description in rows:
        print(f"  {name:<{name_w}}  {family:<{family_w}}  {suits}")
        if family in ("sb3", "ensemble"):
            continue  # the family says what a shipped agent is
        print(f"  {'':<{name_w}}  {'':<{family_w}}  {description}")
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
