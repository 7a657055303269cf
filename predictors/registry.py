"""The forecaster registry: one table of every forecaster by name.

Each :class:`ForecasterEntry` holds the name, the builder (a callable, or a
``"module:function"`` path imported on first use, so that importing the table
imports no forecaster module), a one-line description and what the forecaster
gives: a Gaussian spread (``predict_distribution``), a history longer than the
first release's 20 s, whether it needs torch at run time, whether it reads the
simulator's truth (the oracle, for evaluation only).

:func:`load_forecaster`, :func:`forecaster_names`, the unknown-name errors of the
package and of ``gym.make(..., forecaster=NAME)``, ``ship-landing list`` and the
command-line help, and the list of names in :func:`load_forecaster`'s docstring
all read this table. A new forecaster is its own module plus one call::

    register_forecaster("my_fc", "my_package.my_fc:load_my_fc",
                        description="what it is, in one line", distribution=True)

after which ``load_forecaster("my_fc")`` and ``gym.make(id, forecaster="my_fc")``
build it. :func:`unregister_forecaster` takes an entry out again (tests).

A registration lives in the process that made it: spawned worker processes
(an evaluation with ``--workers N``, N > 1) know it only if the main script makes
it at its top level (see :mod:`agents.policies.registry`).

Builders sit below this module or are named by path, and this module imports
no builder: :mod:`predictors.blend` loads its members through
:func:`load_forecaster` without an import circle.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from predictors._validation import ArgumentTypeError, describe, did_you_mean
from predictors.base import Forecaster

__all__ = [
    "DEFAULT_AR_ORDER",
    "ForecasterEntry",
    "forecaster_entries",
    "forecaster_entry",
    "forecaster_names",
    "load_forecaster",
    "register_forecaster",
    "unregister_forecaster",
]

Builder = Callable[..., Forecaster]

LONG_HISTORY_S = 20.0
"""A forecaster has a *long history* when it reads more than this many seconds
(the first release's forecasters read 40 samples at 0.5 s)."""

DEFAULT_AR_ORDER = 12
"""Order of ``load_forecaster("ar")`` (see its docstring)."""


@dataclass(frozen=True)
class ForecasterEntry:
    """One forecaster of the registry (module docstring)."""

    name: str
    build: Builder | str
    """The builder, or its ``"module:function"`` path (imported on first use)."""
    description: str
    """One line: what it is and what it was fitted on."""
    distribution: bool = False
    """It has a Gaussian spread: ``predict_distribution(history) -> (mean, std)``,
    so ``forecast_spread=True`` and the blend accept it."""
    long_history: bool = False
    """It reads more than :data:`LONG_HISTORY_S` seconds of history."""
    needs_torch: bool = False
    """Building or running it imports torch (the shipped ones do not)."""
    privileged: bool = False
    """It reads the simulator's true motion (the oracle): for evaluation only, and
    built only by the environment (``gym.make(..., forecaster=NAME)``), which binds
    it to each episode's deck; :func:`load_forecaster` refuses it."""
    defaults: Mapping[str, Any] = field(default_factory=dict)
    """Keyword arguments :func:`load_forecaster` passes unless given."""

    @property
    def builder(self) -> Builder:
        """The builder, imported now if the entry names it by path."""
        if not isinstance(self.build, str):
            return self.build
        module, _, attr = self.build.partition(":")
        built: Builder = getattr(importlib.import_module(module), attr)
        return built

    def make(self, **kwargs: Any) -> Forecaster:
        """Build it: the builder called with :attr:`defaults` and ``kwargs``."""
        return self.builder(**{**self.defaults, **kwargs})

    def keywords(self) -> tuple[str, ...]:
        """The keyword arguments the builder takes."""
        return tuple(inspect.signature(self.builder).parameters)

    def gives(self, history: bool = True) -> str:
        """What it gives, in a few words (``ship-landing list``, the docstrings);
        ``history=False`` leaves out the long history (a caller that states it)."""
        parts = ["mean and spread" if self.distribution else "mean"]
        if self.long_history and history:
            parts.append(f"history > {LONG_HISTORY_S:g} s")
        if self.needs_torch:
            parts.append("needs torch")
        if self.privileged:
            parts.append("evaluation only")
        return ", ".join(parts)


_ENTRIES: dict[str, ForecasterEntry] = {}


def register_forecaster(
    name: str,
    build: Builder | str,
    *,
    description: str,
    distribution: bool = False,
    long_history: bool = False,
    needs_torch: bool = False,
    privileged: bool = False,
    defaults: Mapping[str, Any] | None = None,
    replace: bool = False,
) -> ForecasterEntry:
    """Add a forecaster to the table (see :class:`ForecasterEntry` for the fields)
    and return its entry. ``ValueError`` if the name is taken (unless ``replace``),
    empty or not an identifier-like string, or the description is empty."""
    if not isinstance(name, str) or not name.replace("_", "").isalnum():
        raise ValueError(f"name: a forecaster name is letters, digits and _, got {name!r}")
    if name in _ENTRIES and not replace:
        raise ValueError(f"name: forecaster {name!r} is already registered")
    if not isinstance(build, str) and not callable(build):
        raise ValueError(f"build: expected a callable or 'module:function', got {describe(build)}")
    if isinstance(build, str) and ":" not in build:
        raise ValueError(f"build: expected 'module:function', got {build!r}")
    if not isinstance(description, str) or not description.strip():
        raise ValueError(f"description: forecaster {name!r} needs a one-line description")
    entry = ForecasterEntry(
        name,
        build,
        description.strip(),
        distribution=bool(distribution),
        long_history=bool(long_history),
        needs_torch=bool(needs_torch),
        privileged=bool(privileged),
        defaults=MappingProxyType(dict(defaults or {})),
    )
    _ENTRIES[name] = entry
    _document()
    return entry


def unregister_forecaster(name: str) -> ForecasterEntry:
    """Take ``name`` out of the table and return its entry (``KeyError`` if absent)."""
    entry = _ENTRIES.pop(name)
    _document()
    return entry


def forecaster_entries(privileged: bool = False) -> tuple[ForecasterEntry, ...]:
    """Every entry in registration order; the privileged ones (the oracle) only
    with ``privileged=True``."""
    return tuple(e for e in _ENTRIES.values() if privileged or not e.privileged)


def forecaster_names(privileged: bool = False) -> tuple[str, ...]:
    """Names accepted by :func:`load_forecaster`; with ``privileged=True`` also
    those only the environment builds (``"oracle"``): every name ``gym.make(...,
    forecaster=NAME)`` accepts."""
    return tuple(e.name for e in forecaster_entries(privileged))


def _unknown(field_name: str, name: object, allowed: tuple[str, ...], tail: str = "") -> str:
    hint = did_you_mean(name, allowed)
    return (
        f"{field_name}: unknown forecaster {name!r}; {hint + ' ' if hint else ''}"
        f"allowed: {', '.join(allowed)}{tail}"
    )


def forecaster_entry(
    name: str, field_name: str = "name", privileged: bool = True, tail: str = ""
) -> ForecasterEntry:
    """The entry of ``name``. An unknown name raises ``ValueError`` naming
    ``field_name``, the nearest names and the allowed ones (with ``tail`` after
    them); a name that is not a string raises :class:`ArgumentTypeError` (also a
    ``ValueError``). ``privileged=False`` treats the oracle as unknown."""
    allowed = forecaster_names(privileged)
    if not isinstance(name, str):
        raise ArgumentTypeError(
            f"{field_name}: must be one of {', '.join(allowed)}{tail}, got {describe(name)}"
        )
    entry = _ENTRIES.get(name)
    if entry is None:
        raise ValueError(_unknown(field_name, name, allowed, tail))
    if entry.privileged and not privileged:
        raise ValueError(
            f"{field_name}: {name!r} reads the simulator's true motion, so only the "
            f'environment builds it: gym.make(..., forecaster="{name}")'
        )
    return entry


def load_forecaster(name: str, **kwargs: Any) -> Forecaster:
    # the docstring is written from the table (_document)
    entry = forecaster_entry(name, privileged=False)
    allowed = entry.keywords()
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise ValueError(
            f"load_forecaster({name!r}): unknown keyword(s) {unknown}; "
            f"allowed: {', '.join(allowed)}"
        )
    return entry.make(**kwargs)


_LOAD_DOC = """Build a forecaster by name (see :func:`forecaster_names`).

``"lstm"`` loads the shipped multi-horizon weights (dt 0.5 s, window 40,
horizon 20) into the torch-free runtime; ``path=`` loads another export.
``"ar"``, ``"persistence"`` and ``"linear"`` take ``dt``, ``window``,
``horizon`` (and ``order``, ``ridge`` for AR). ``"ar"`` defaults to order
:data:`DEFAULT_AR_ORDER` = 12, the best order at most leads and channels of
``scripts/studies/forecast_benchmark.py`` on noisy sea-state-5 windows; the class's own
default, 8 = 2K for four noise-free sines, is the paper's one-step case.
The forecasters for irregular seas read a long history; their settings were
chosen on irregular validation seas by ``python -m scripts.studies.forecast_validation``,
and their shipped files in ``assets/forecaster`` are overridden by keywords
(``path=`` loads another file; each builder's docstring lists its keywords).

The names, from :mod:`predictors.registry` (what each gives in brackets):

{names}

An unknown name or keyword raises ``ValueError`` (an unknown name with the
nearest names); the classes check the values (numbers must be numbers: no
bools, no strings). ``"oracle"`` is built only by the environment
(``gym.make(..., forecaster="oracle")``).
"""


def _document() -> None:
    """Write the table's names into :func:`load_forecaster`'s docstring (not under
    ``python -OO``, which drops docstrings)."""
    if sys.flags.optimize >= 2:
        return
    names = "\n".join(
        f'* ``"{e.name}"``: {e.description} ({e.gives()})'
        for e in forecaster_entries(privileged=True)
    )
    load_forecaster.__doc__ = _LOAD_DOC.replace("{names}", names)


# The shipped forecasters, in the order of forecaster_names().
register_forecaster(
    "lstm",
    "predictors.lstm:load_lstm",
    description="the shipped composite LSTM, trained on the sine seas (sea_state_5)",
)
register_forecaster(
    "ar",
    "predictors.baselines:AutoRegressive",
    description="AR fitted on the history window itself, run recursively",
    defaults={"order": DEFAULT_AR_ORDER},
)
register_forecaster(
    "persistence",
    "predictors.baselines:Persistence",
    description="the last measurement, repeated",
)
register_forecaster(
    "linear",
    "predictors.baselines:LinearExtrapolation",
    description="linear extrapolation through the last two samples (the one-step task)",
)
register_forecaster(
    "ar_long",
    "predictors.ar_long:load_ar_long",
    description="AR fitted on a long history window (assets/forecaster/ar_long.json)",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "ar_long_20min",
    "predictors.ar_long:load_ar_long_20min",
    description="ar_long fitted on 20 minutes of history instead of 5 "
    "(assets/forecaster/ar_long_20min.json)",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "kalman",
    "predictors.kalman:load_kalman",
    description="a Kalman filter on damped resonant modes per channel "
    "(assets/forecaster/kalman.json)",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "linear_direct",
    "predictors.linear_direct:load_linear_ss5",
    description="a least-squares map from history to every lead, fitted on the "
    "shipped LSTM's (sine-sea) training data",
    distribution=True,
)
register_forecaster(
    "linear_irregular",
    "predictors.linear_direct:load_linear_irregular",
    description="the same map fitted on irregular sea-state-5 seas",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "lstm_sea",
    "predictors.lstm:load_lstm_sea",
    description="the composite LSTM retrained for real seas (irregular sea states 3-7 "
    "and the sine seas) with a calibrated spread head",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "lstm_sea_long",
    "predictors.lstm:load_lstm_sea_long",
    description="lstm_sea whose initial state comes from a spectral summary of a long history",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "lstm_ship_long",
    "predictors.lstm:load_lstm_ship_long",
    description="lstm_sea_long's network retrained on the v2 ship sea across hull classes "
    "and spectral shapes",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "lstm_ar_blend",
    "predictors.blend:load_lstm_ar_blend",
    description="a gated mix of lstm_sea_long and ar_long per lead and channel, "
    "weighted by their own spreads",
    distribution=True,
    long_history=True,
)
register_forecaster(
    "oracle",
    "predictors.oracle:OracleForecaster",
    description="the true future motion, bound to each episode by the environment "
    "(spread zero with forecast_spread=True)",
    privileged=True,
)
