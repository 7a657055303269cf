"""The sea registry: one table of every sea an environment can fly by name (``sea=NAME``).

Each entry (:class:`SeaEntry`) holds the sea's builder, its family, a one-line
description, the environment versions it suits, whether every reset draws a new one,
the ``sea_options`` keys it takes and how ``amplitude_scale`` scales it. Everything
that names seas reads this table: :func:`deck_model` (the dispatch),
:func:`preset_names`, :func:`preset_options` and :func:`check_preset_options`, the
error for an unknown name (:func:`unknown_sea_error`, with the nearest names), the
environments' ``SeaSource`` and keyword hints, ``ship-landing list``, the ``--sea``
help of ``ship-landing evaluate``, the environments' docstrings and the seas table of
``docs/environments.md`` (``tests/deck/test_sea_registry.py`` checks that they agree).

A new sea is its module and one :func:`register_sea` call::

    register_sea(SeaEntry("calm", build_calm, family="sine", description="...",
                          options=("period_s",)))

after which ``gym.make(env_id, sea="calm", sea_options={"period_s": 9.0})`` flies it.

The builders of the irregular and ship seas are named by ``"module:attribute"``
strings and imported on their first use, as Gymnasium's entry points are:
:mod:`ship_landing_env.seas` builds on the sine model of
:mod:`ship_landing_env.deck.models`, so importing the seas here, in the package that
model belongs to, would close an import circle.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ship_landing_env.deck.models import CHANNELS, CompositeSineDeck, scaled_sine_deck
from ship_landing_env.deck.presets import knox_deck, sea_state_5_deck, sea_state_5_paper_deck
from ship_landing_env.validation import check_number, did_you_mean, join_or

__all__ = [
    "DEFAULT_SEA",
    "SCALE_OPTION",
    "SeaEntry",
    "check_preset_options",
    "deck_model",
    "default_env_ids",
    "preset_names",
    "preset_options",
    "random_seas",
    "register_sea",
    "sea_entries",
    "sea_entry",
    "seas_rst",
    "seas_taking",
    "suited_env_ids",
    "unknown_sea_error",
    "unregister_sea",
]

DEFAULT_SEA = "sea_state_5"
"""The sea of an environment given none (``LandingEnv``'s default ``sea``)."""
SCALE_OPTION = "amplitude_scale"
"""The option every sea takes: its amplitudes times a factor in (0, 2] (default 1)."""
VERSIONS: tuple[str, ...] = ("v0", "v1", "v2")
"""The environment versions, in order."""

Builder = Callable[..., CompositeSineDeck]
Scaler = Callable[[Any, float], CompositeSineDeck]
_REF = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


def _resolve(ref: Any) -> Any:
    """The object a ``"module:attribute"`` string names (imported now), or ``ref`` itself."""
    if not isinstance(ref, str):
        return ref
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class SeaEntry:
    """One sea of the registry.

    ``builder(rng=rng, **options)`` returns the deck model (a
    :class:`~ship_landing_env.deck.models.CompositeSineDeck`) of one draw; ``rng`` is a
    Generator, an int seed or None. ``options`` are the ``sea_options`` keys it takes
    besides ``amplitude_scale``, which every sea takes: ``scale(deck, factor)`` applies
    it (default: every sine's amplitude times the factor, name kept). ``builder``,
    ``options`` and ``scale`` may each be a ``"module:attribute"`` string, imported on
    first use."""

    name: str
    """What ``sea=`` takes: lower case, digits and underscores."""
    builder: Builder | str
    family: str
    """The kind of model: ``"sine"`` (a few sines per channel), ``"irregular"`` (a
    wave spectrum through the frigate's RAOs), ``"ship_sea"`` (the six-dof ship sea)."""
    description: str
    """One line for listings and help."""
    options: tuple[str, ...] | str = ()
    random: bool = True
    """Whether every reset draws a new sea (False: every episode the same model)."""
    versions: tuple[str, ...] = VERSIONS
    """The environment versions it suits (``"v0"``, ``"v1"``, ``"v2"``)."""
    scale: Scaler | str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise ValueError(f"name: lower case letters, digits and underscores, got {self.name!r}")
        for key in ("builder", "scale", "options"):
            ref = getattr(self, key)
            if isinstance(ref, str) and not _REF.match(ref):
                raise ValueError(f"{key}: expected 'module:attribute', got {ref!r}")
        if not (isinstance(self.builder, str) or callable(self.builder)):
            raise ValueError(
                f"builder: expected a callable or 'module:attribute', got {self.builder!r}"
            )
        if not (self.scale is None or isinstance(self.scale, str) or callable(self.scale)):
            raise ValueError(
                f"scale: expected a callable, 'module:attribute' or None, got {self.scale!r}"
            )
        for key in ("family", "description"):
            if not isinstance(getattr(self, key), str) or not getattr(self, key):
                raise ValueError(f"{key}: expected a non-empty string, got {getattr(self, key)!r}")
        if not isinstance(self.options, str):
            keys = tuple(self.options)
            if SCALE_OPTION in keys or not all(isinstance(k, str) for k in keys):
                raise ValueError(
                    f"options: key names besides {SCALE_OPTION!r} (which every sea takes), "
                    f"got {self.options!r}"
                )
            object.__setattr__(self, "options", keys)
        versions = tuple(self.versions)
        if not versions or any(v not in VERSIONS for v in versions):
            raise ValueError(f"versions: some of {', '.join(VERSIONS)}, got {self.versions!r}")
        object.__setattr__(self, "versions", versions)

    def option_keys(self) -> tuple[str, ...]:
        """Every ``sea_options`` key it takes, ``amplitude_scale`` last."""
        return (*tuple(_resolve(self.options)), SCALE_OPTION)

    def build(self, rng: Any, options: Mapping[str, Any], scale: float = 1.0) -> CompositeSineDeck:
        """One draw, ``amplitude_scale`` applied (the options are not checked here)."""
        deck: CompositeSineDeck = _resolve(self.builder)(rng=rng, **options)
        if scale == 1.0:
            return deck
        scaler = scaled_sine_deck if self.scale is None else _resolve(self.scale)
        return scaler(deck, scale)


_SEAS: dict[str, SeaEntry] = {}


def register_sea(entry: SeaEntry, *, replace: bool = False) -> SeaEntry:
    """Add ``entry`` to the registry (``replace=True`` to replace a sea of that name);
    it is then a ``sea`` of every environment, of :func:`deck_model`, the listings and
    the messages. The registry is the process's: worker processes that are started
    afresh (``ship-landing evaluate --workers``, ``SubprocVecEnv`` with ``spawn``) know
    the sea only if the module they import registers it."""
    if not isinstance(entry, SeaEntry):
        raise ValueError(f"entry: expected a SeaEntry, got {entry!r}")
    if entry.name in _SEAS and not replace:
        raise ValueError(f"name: a sea {entry.name!r} is registered already (replace=True)")
    _SEAS[entry.name] = entry
    return entry


def unregister_sea(name: str) -> SeaEntry:
    """Remove the sea ``name`` (a test's teardown); returns its entry."""
    entry = sea_entry(name)
    del _SEAS[name]
    return entry


def sea_entries() -> tuple[SeaEntry, ...]:
    """Every registered sea, in registration order."""
    return tuple(_SEAS.values())


def preset_names() -> tuple[str, ...]:
    """The names :func:`deck_model` and ``sea=`` take, in registration order."""
    return tuple(_SEAS)


def random_seas() -> tuple[str, ...]:
    """The seas drawn anew from the environment's RNG at every reset."""
    return tuple(e.name for e in _SEAS.values() if e.random)


def unknown_sea_error(field: str, name: Any, noun: str = "sea", also: str = "") -> ValueError:
    """The error for a sea name that is not registered: ``field`` and ``noun`` name
    what was typed, the nearest names are suggested and the registered ones listed
    (``also`` adds what else is accepted)."""
    names = preset_names()
    hint = did_you_mean(name, names)
    what = f"{noun} {name!r}" if noun else repr(name)
    return ValueError(
        f"{field}: unknown {what}; {hint + ' ' if hint else ''}allowed: {', '.join(names)}{also}"
    )


def sea_entry(name: Any, field: str = "name", noun: str = "sea") -> SeaEntry:
    """The entry of sea ``name``; :func:`unknown_sea_error` if there is none."""
    entry = _SEAS.get(name) if isinstance(name, str) else None
    if entry is None:
        raise unknown_sea_error(field, name, noun)
    return entry


def preset_options(name: str) -> tuple[str, ...]:
    """The option keys :func:`deck_model` takes for sea ``name`` (besides ``rng``):
    the ``sea_options`` keys of an environment flying that sea."""
    return sea_entry(name, noun="deck model").option_keys()


def seas_taking(key: str) -> tuple[str, ...]:
    """The seas whose options include ``key``, in registration order."""
    return tuple(n for n in preset_names() if key in preset_options(n))


def _key_hint(name: str, key: Any, allowed: tuple[str, ...]) -> str:
    """Where an unknown option ``key`` of sea ``name`` belongs, or the nearest keys."""
    homes = [p for p in seas_taking(key) if p != name] if isinstance(key, str) else []
    if homes:
        seas = join_or(['"' + p + '"' for p in homes])
        return f"{key!r} is an option of sea={seas}"
    return did_you_mean(key, allowed)


def check_preset_options(name: str, options: Mapping[str, Any], field: str) -> None:
    """``ValueError`` naming ``field`` (``"sea_options"``, or ``"overrides"`` for
    :func:`deck_model`) for keys of ``options`` that sea ``name`` does not take:
    the allowed keys, and for each unknown key the seas that take it or the
    nearest allowed keys."""
    allowed = preset_options(name)
    unknown = sorted((k for k in options if k not in allowed), key=str)
    if not unknown:
        return
    keys = ", ".join(map(repr, unknown))
    hints = []
    for key in unknown:
        hint = _key_hint(name, key, allowed)
        if hint and len(unknown) > 1 and not hint.startswith(repr(key)):
            hint = f"{key!r}: {hint}"  # which key a suggestion is for
        if hint:
            hints.append(hint)
    raise ValueError(
        f"{field}: unknown key{'s' if len(unknown) > 1 else ''} {keys} for sea {name!r} "
        f"(allowed: {', '.join(allowed)})" + "".join(f"; {h}" for h in hints)
    )


def deck_model(
    name: str,
    rng: np.random.Generator | int | None = None,
    **overrides: Any,
) -> CompositeSineDeck:
    """Build the deck model of sea ``name`` (one of {names}).

    {seas}

    ``rng`` draws a random sea (a Generator, an int seed, or None for fresh entropy);
    ``overrides`` are the sea's ``sea_options`` (:func:`preset_options`). Every sea
    takes ``amplitude_scale`` (in (0, 2], default 1), which multiplies every
    component's amplitude after the draw (the periods and phases are those of the
    unscaled draw): calmer or rougher versions of the same seas, for training
    curricula. The sine seas take ``heave``/``pitch``/``roll``, a channel's components
    (list of (amplitude, angular frequency, phase)), and ``sea_state_5`` also
    ``n_components`` (an integer in 1..2000, default 4), the sines per channel.

    ``"irregular"`` is :func:`ship_landing_env.seas.irregular_deck` (options ``sea_state``
    2–8, ``heading_deg`` and ``speed_kn`` as a value, a ``(lo, hi)`` range or None to
    draw them, ``hs_m``, ``tp_s``, ``spectrum``, ``gamma``, ``spreading_s``,
    ``n_components``); its channels refer to the ship's centre of gravity, the pad is
    at :data:`ship_landing_env.FLIGHT_DECK_LEVER_ARM`. ``"ship_sea"`` is the ``-v2`` sea,
    :func:`ship_landing_env.seas.ship_sea.ship_sea_deck` (a wind sea from
    ``wind_from_deg``, an optional swell, six-dof motion; options
    :data:`~ship_landing_env.seas.ship_sea.SHIP_SEA_OPTIONS`).
    """
    entry = sea_entry(name, noun="deck model")
    overrides = dict(overrides)
    scale = check_number(SCALE_OPTION, overrides.pop(SCALE_OPTION, 1.0), 0.0, 2.0, lo_open=True)
    check_preset_options(name, overrides, "overrides")
    return entry.build(rng, overrides, scale)


def suited_env_ids(name: str) -> tuple[str, ...]:
    """The ``ShipLanding`` ids of the versions sea ``name`` suits, in registration order."""
    from ship_landing_env import ENV_IDS

    versions = sea_entry(name).versions
    return tuple(i for i in ENV_IDS if i.rpartition("-")[2] in versions)


def default_env_ids(name: str) -> tuple[str, ...]:
    """The ``ShipLanding`` ids that fly sea ``name`` unless told otherwise (their
    registered ``sea``, or :data:`DEFAULT_SEA`)."""
    import gymnasium as gym

    from ship_landing_env import ENV_IDS

    sea_entry(name)
    return tuple(i for i in ENV_IDS if gym.spec(i).kwargs.get("sea", DEFAULT_SEA) == name)


def seas_rst() -> str:
    """The registered seas as reStructuredText bullets, for docstrings."""
    lines = []
    for e in sea_entries():
        drawn = "random per episode" if e.random else "the same every episode"
        lines.append(f'- ``"{e.name}"`` ({e.family}, {drawn}): {e.description}')
    return "\n".join(lines)


for _entry in (
    SeaEntry(
        "knox",
        knox_deck,
        family="sine",
        description="Huang's Knox-class fit: four sines per channel",
        options=CHANNELS,
        random=False,
    ),
    SeaEntry(
        "sea_state_5_paper",
        sea_state_5_paper_deck,
        family="sine",
        description="the source paper's representative sea-state-5 set",
        options=CHANNELS,
        random=False,
    ),
    SeaEntry(
        "sea_state_5",
        sea_state_5_deck,
        family="sine",
        description="a random sea of the paper's Table 1, four sines per channel",
        options=(*CHANNELS, "n_components"),
    ),
    SeaEntry(
        "irregular",
        "ship_landing_env.seas.irregular:irregular_deck",
        family="irregular",
        description="a JONSWAP sea by NATO sea state through the frigate's RAOs, "
        "heading and speed drawn",
        options="ship_landing_env.seas.irregular:IRREGULAR_OPTIONS",
        versions=("v1", "v2"),
        scale="ship_landing_env.seas.irregular:scaled_sea",
    ),
    SeaEntry(
        "ship_sea",
        "ship_landing_env.seas.ship_sea:ship_sea_deck",
        family="ship_sea",
        description="a wind sea from the wind plus swell, the ship on a recovery course "
        "with sway and yaw",
        options="ship_landing_env.seas.ship_sea:SHIP_SEA_OPTIONS",
        versions=("v2",),
        scale="ship_landing_env.seas.ship_sea:scaled_ship_sea",
    ),
):
    register_sea(_entry)
del _entry

if deck_model.__doc__:  # None under python -OO
    deck_model.__doc__ = deck_model.__doc__.replace(
        "{names}", ", ".join(f'``"{n}"``' for n in preset_names())
    ).replace("{seas}", seas_rst().replace("\n", "\n    "))
