"""Deck-motion series of the ``-v2`` ship sea across hull classes and spectral shapes:
the training data of a forecaster that is to hold on seas it never saw.

Each fitting sea is ``deck_model("ship_sea", sea_state=s, ship=c, ...)`` for a hull
class ``c`` of the *training* families (``scripts.studies.window_calibration``: the
frigate and the destroyer) and a sea state ``s``, with its spectrum drawn per sea
(domain randomisation): with probability ``swell_share`` the ``-v2`` sea (Torsethaugen
wind sea + swell), otherwise a JONSWAP wind sea without swell whose peak enhancement
γ is uniform in ``gamma_range`` (default 1–5). The wind, and with it the wind sea,
comes from within 30° of the bow, as the ``-v2`` ids draw it. The held-out families
are kept out by construction: no patrol vessel, and γ never reaches the ``peaked``
family's 7.

Seeds: ``FIT_SEED0 + 100_000·k_c + 1_000·s + i`` (``k_c`` the class's index in
``window_calibration.FAMILIES``), a block that none of ``window_calibration``'s splits
(7,000,000–7,399,999) reaches. Validation uses ``window_calibration``'s own
validation seas of the training families (:func:`validation_series`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from scripts.studies.irregular_data import measure
from scripts.studies.window_calibration import FAMILIES, TRAINING, sea

FIT_SEED0 = 8_000_000
"""First seed of the fitting seas (see the module docstring)."""
GAMMA_RANGE = (1.0, 5.0)
"""γ of the JONSWAP fitting seas: below the held-out ``peaked`` family's 7."""
SWELL_SHARE = 0.5
"""Share of fitting seas that are the ``-v2`` sea (wind sea + swell)."""
_PER_STATE = 1_000


def fit_seed(ship: str, sea_state: int, i: int) -> int:
    """Seed of fitting sea ``i`` of one hull class and sea state."""
    if ship not in TRAINING:
        raise ValueError(f"ship: must be a training family's hull {TRAINING}, got {ship!r}")
    if not 0 <= i < _PER_STATE:
        raise ValueError(f"i: must be in [0, {_PER_STATE}), got {i!r}")
    return FIT_SEED0 + 100_000 * list(FAMILIES).index(ship) + 1_000 * int(sea_state) + int(i)


def fit_sea(
    ship: str,
    sea_state: int,
    i: int,
    gamma_range: tuple[float, float] = GAMMA_RANGE,
    swell_share: float = SWELL_SHARE,
) -> tuple[Any, int, dict[str, Any]]:
    """One fitting sea: the deck model, its seed and the spectrum drawn for it."""
    from ship_landing_env.deck import deck_model

    seed = fit_seed(ship, sea_state, i)
    rng = np.random.default_rng(seed)
    wind = float(rng.uniform(-30.0, 30.0))
    if rng.uniform() < swell_share:
        opts: dict[str, Any] = {"swell": True}
    else:
        opts = {"swell": False, "gamma": float(rng.uniform(*gamma_range))}
    model = deck_model(
        "ship_sea", rng=rng, sea_state=int(sea_state), wind_from_deg=wind, ship=ship, **opts
    )
    return model, seed, opts


def _series(models: Sequence[Any], seeds: Sequence[int], n: int, dt: float, t0: float):
    times = t0 + dt * np.arange(n, dtype=np.float64)
    truth = np.stack([m.motion(times) for m in models])
    measured = np.stack([measure(x, s) for x, s in zip(truth, seeds)])
    return truth, measured


def fit_series(
    ships: Sequence[str],
    sea_states: Sequence[int],
    n_seas: int,
    n: int,
    dt: float,
    gamma_range: tuple[float, float] = GAMMA_RANGE,
    swell_share: float = SWELL_SHARE,
    progress: bool = False,
) -> tuple[NDArray[np.float64], list[dict[str, Any]]]:
    """True motion ``(S, n, 3)`` of ``n_seas`` fitting seas per class and sea state, and
    one record per sea (class, sea state, seed, spectrum)."""
    from tqdm import tqdm

    keys = [(c, s, i) for c in ships for s in sea_states for i in range(n_seas)]
    out = np.empty((len(keys), n, 3))
    records: list[dict[str, Any]] = []
    times = 100.0 + dt * np.arange(n, dtype=np.float64)
    for k, (c, s, i) in enumerate(tqdm(keys, desc="ship seas", disable=not progress)):
        model, seed, opts = fit_sea(c, s, i, gamma_range, swell_share)
        out[k] = model.motion(times)
        records.append({"ship": c, "sea_state": s, "seed": seed, **opts})
    return out, records


def validation_series(
    families: Sequence[str], sea_states: Sequence[int], n_seas: int, n: int, dt: float
) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """``{"<family> sea state s": (measured, truth)}`` on ``window_calibration``'s
    validation seas (the same seas its ``--split val`` reports score)."""
    groups: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    for fam in families:
        for s in sea_states:
            pairs = [sea(fam, "val", s, i) for i in range(n_seas)]
            truth, measured = _series([p[0] for p in pairs], [p[1] for p in pairs], n, dt, 100.0)
            groups[f"{fam} sea state {s}"] = (measured, truth)
    return groups
