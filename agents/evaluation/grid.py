"""The grid of an operating envelope: its cells (sea state × wind speed × wind
direction), their seeds and the env keyword arguments each cell flies
(:mod:`agents.evaluation.envelope` runs and scores them)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from agents.evaluation.run import EvalSpec
from agents.evaluation.seeding import cell_seed, envelope_episode_seed
from ship_landing_env.deck.registry import DEFAULT_SEA, seas_taking
from ship_landing_env.validation import check_integer, check_number

__all__ = [
    "SEA_STATE_FAMILIES",
    "SINE_ID_CELL_SEA",
    "Cell",
    "Grid",
    "cell_env_kwargs",
    "cell_seed",
    "cell_spec",
    "check_wind_supported",
    "envelope_episode_seed",
    "sea_family",
]


def grid_coordinate(x: float) -> float:
    """A grid coordinate as stored and compared (1e-6 resolution)."""
    return round(float(x), 6)


@dataclass(frozen=True)
class Cell:
    """One cell of the grid; ``index`` is its place in :meth:`Grid.cells`."""

    index: int
    sea_state: int
    wind_speed_kn: float | None = None
    wind_direction_deg: float | None = None

    @property
    def key(self) -> tuple[int, float | None, float | None]:
        """The cell's identity (its coordinates), independent of the grid."""
        return (self.sea_state, self.wind_speed_kn, self.wind_direction_deg)

    @property
    def has_wind(self) -> bool:
        return self.wind_speed_kn is not None

    def label(self) -> str:
        if not self.has_wind:
            return f"sea state {self.sea_state}"
        return (
            f"sea state {self.sea_state}, wind {self.wind_speed_kn:g} kn "
            f"from {self.wind_direction_deg:g}°"
        )


def _values(flag: str, values: Sequence[float] | None) -> tuple[float, ...]:
    if values is None:
        return ()
    out = []
    for v in values:
        out.append(grid_coordinate(check_number(flag, v)))
    if len(out) != len(set(out)):
        dup = sorted({v for v in out if out.count(v) > 1})
        raise ValueError(f"{flag}: each value once, got {', '.join(f'{d:g}' for d in dup)} twice")
    return tuple(sorted(out))


@dataclass(frozen=True)
class Grid:
    """Sea states × wind speeds × wind directions. No wind axes (both empty):
    one cell per sea state, and no ``wind`` keyword is passed to the env."""

    sea_states: tuple[int, ...]
    wind_speeds_kn: tuple[float, ...] = ()
    wind_directions_deg: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        states = list(self.sea_states or ())
        if not states:
            raise ValueError("--sea-states: empty; give at least one sea state, e.g. 4 5 6")
        states = [check_integer("--sea-states", s, 2, 8) for s in states]
        if len(set(states)) != len(states):
            raise ValueError("--sea-states: each sea state once")
        object.__setattr__(self, "sea_states", tuple(sorted(states)))
        speeds = _values("--wind-speeds-kn", self.wind_speeds_kn)
        dirs = _values("--wind-directions-deg", self.wind_directions_deg)
        if bool(speeds) != bool(dirs):
            raise ValueError(
                "--wind-speeds-kn and --wind-directions-deg: give both (or neither, for a "
                "grid of sea states only)"
            )
        for v in speeds:  # the env checks its own upper limit
            if v < 0.0:
                raise ValueError(f"--wind-speeds-kn: must be >= 0 kn, got {v:g}")
        for d in dirs:
            if not 0.0 <= d < 360.0:
                raise ValueError(
                    f"--wind-directions-deg: must be in [0, 360) ° relative to the bow, got {d:g}"
                )
        object.__setattr__(self, "wind_speeds_kn", speeds)
        object.__setattr__(self, "wind_directions_deg", dirs)

    @property
    def has_wind(self) -> bool:
        return bool(self.wind_speeds_kn)

    def cells(self) -> list[Cell]:
        """Every cell: sea state (slowest), then wind speed, then direction."""
        if not self.has_wind:
            return [Cell(i, s) for i, s in enumerate(self.sea_states)]
        prod = itertools.product(self.sea_states, self.wind_speeds_kn, self.wind_directions_deg)
        return [Cell(i, s, v, d) for i, (s, v, d) in enumerate(prod)]

    def to_json(self) -> dict[str, Any]:
        return {
            "sea_states": list(self.sea_states),
            "wind_speeds_kn": list(self.wind_speeds_kn) or None,
            "wind_directions_deg": list(self.wind_directions_deg) or None,
        }


SEA_STATE_FAMILIES: tuple[str, ...] = seas_taking("sea_state")
"""Sea presets drawn by NATO sea state (``sea_options={"sea_state": s}``, read from the
sea registry): a cell of an id registered with one of them flies that family; any
other id flies :data:`SINE_ID_CELL_SEA`."""
SINE_ID_CELL_SEA = "irregular"
"""The sea the cells of an id registered with a sine sea fly (a sine sea has no sea
state to sweep)."""


def check_wind_supported(env_id: str) -> None:
    """``ValueError`` unless ``gym.make(env_id, wind=...)`` is accepted."""
    from agents.evaluation.run import env_kwarg_names

    if "wind" not in env_kwarg_names(env_id):
        raise ValueError(
            f"--wind-speeds-kn/--wind-directions-deg: {env_id} takes no 'wind' keyword "
            "(this version of the environments has no wind); omit the wind axes to sweep "
            "the sea states only"
        )


def cell_env_kwargs(
    env_id: str, cell: Cell, episode_seconds: float | None = None
) -> dict[str, Any]:
    """The env keyword arguments of ``cell``: an irregular sea of its sea state
    (the id's other registered sea options kept) and, for a cell with wind, the
    id's registered wind options with the cell's speed and direction."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the environments)

    registered = gym.spec(env_id).kwargs
    sea_options: dict[str, Any] = {}
    sea = registered.get("sea", DEFAULT_SEA)
    if sea in SEA_STATE_FAMILIES:
        sea_options.update(registered.get("sea_options") or {})
    else:  # a sine id: its cells fly the irregular sea of each sea state
        sea = SINE_ID_CELL_SEA
    sea_options["sea_state"] = int(cell.sea_state)
    kwargs: dict[str, Any] = {"sea": sea, "sea_options": sea_options}
    if cell.has_wind:
        base = registered.get("wind")
        wind = dict(base) if isinstance(base, Mapping) else {}
        wind.update(speed_kn=cell.wind_speed_kn, direction_deg=cell.wind_direction_deg)
        kwargs["wind"] = wind
    if episode_seconds is not None:
        kwargs["episode_seconds"] = float(episode_seconds)
    return kwargs


def sea_family(env_id: str) -> str:
    """The sea preset an id's cells fly: its registered one when that is drawn by sea
    state (:data:`SEA_STATE_FAMILIES`), else :data:`SINE_ID_CELL_SEA`."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the environments)

    sea = gym.spec(env_id).kwargs.get("sea", DEFAULT_SEA)
    return str(sea) if sea in SEA_STATE_FAMILIES else SINE_ID_CELL_SEA


def cell_spec(env_id: str, policy: str, cell: Cell, episode_seconds: float | None) -> EvalSpec:
    return EvalSpec(
        policy, env_id, sea_family(env_id), cell_env_kwargs(env_id, cell, episode_seconds)
    )
