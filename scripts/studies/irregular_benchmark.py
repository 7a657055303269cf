"""Scoring forecasters on irregular seas: the engine of the irregular benchmark
(:mod:`scripts.studies.forecast_benchmark`, ``--suite irregular``) and of the validation
study (:mod:`scripts.studies.forecast_validation`). A module of the forecaster scripts,
with no command line of its own.

One :class:`SeaSet` per sea state and split: seeded irregular seas
(:mod:`scripts.studies.irregular_data`), each sampled every ``dt`` with the data link's
noise, and forecast origins every ``stride`` samples after ``max_window`` rows,
so every forecaster (whatever its own window) is scored on the same origins.
Forecasts are scored against the **noise-free** truth:

* NRMSE per lead and channel: RMSE over all origins of all seas, divided by the
  channel's standard deviation over the set's true motion. ``pad`` is the same
  for the pad height at the flight-deck lever arm, from the forecast channels.
* Rest prediction, "the deck will be at rest over the next ``rest_s``" at the
  flight-deck pad (:func:`rest_predicted_pad`), against the model on a 0.05 s
  grid; precision and recall of the positive class.
* Calibration, for forecasters with ``predict_distribution``: coverage of the
  ±1σ, ±1.645σ (90 %) and ±2σ Gaussian intervals per lead and channel, and the
  Gaussian CRPS divided by the channel's standard deviation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from tqdm.auto import tqdm

from predictors.linear_direct import LinearDirect, NormalEquations
from scripts.studies.deck_data import (
    BENCH_SEED0,
    TRAIN_SEED0,
    VAL_SEED0,
    random_seas,
    sample_series,
)
from scripts.studies.irregular_data import link_noise_std, measure, sea_seeds, sea_series
from ship_landing_env import FLIGHT_DECK_LEVER_ARM
from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.rest import RestCriteria, at_rest, model_at_rest, pad_height_from_motion

Z_LEVELS: tuple[float, ...] = (1.0, 1.6448536269514722, 2.0)
"""Half-widths (in σ) of the intervals whose coverage is reported."""
NOMINAL: tuple[float, ...] = (0.6826894921370859, 0.9, 0.9544997361036416)
"""Their nominal Gaussian coverage."""


@dataclass
class SeaSet:
    """Sampled seas of one sea state and split, and the shared forecast origins."""

    sea_state: int | str
    seeds: list[int]
    models: list[CompositeSineDeck]
    truth: NDArray[np.float64]
    """(S, n, 3) true motion."""
    measured: NDArray[np.float64]
    """(S, n, 3) as the data link delivers it."""
    origins: NDArray[np.intp]
    """Index of the first forecast row (the history ends one row before)."""
    dt: float
    horizon: int

    @property
    def channel_std(self) -> NDArray[np.float64]:
        return np.asarray(self.truth.reshape(-1, 3).std(axis=0))

    def windows(self, sea: int, window: int) -> tuple[NDArray, NDArray]:
        """Histories ``(O, window, 3)`` and true futures ``(O, horizon, 3)`` of one sea."""
        hist = self.measured[sea, self.origins[:, None] - window + np.arange(window)]
        fut = self.truth[sea, self.origins[:, None] + np.arange(self.horizon)]
        return hist, fut


SINE = "sine"
"""The ``sea_state`` of a set of the paper's Table-1 sine seas (``sea_state_5`` presets)."""


def sine_seeds(split: str, n: int) -> list[int]:
    """Seeds of ``n`` sine seas of one split: :mod:`scripts.studies.deck_data`'s ranges."""
    base = {"train": TRAIN_SEED0, "val": VAL_SEED0, "bench": BENCH_SEED0}
    if split not in base:
        raise ValueError(f"split: expected 'train', 'val' or 'bench', got {split!r}")
    return [base[split] + i for i in range(n)]


def make_set(
    split: str,
    sea_state: int | str,
    n_seas: int,
    series_s: float,
    dt: float,
    max_window: int,
    stride: int,
    horizon: int,
) -> SeaSet:
    """The seas of ``split`` (``"train"``, ``"val"`` or ``"bench"``) for one sea state,
    or the Table-1 sine seas for ``sea_state="sine"`` (with the same data-link noise)."""
    n = int(round(series_s / dt))
    if n < max_window + horizon:
        raise ValueError(
            f"series_s: {series_s} s holds {n} samples, fewer than max window {max_window} "
            f"+ horizon {horizon}"
        )
    models: list[CompositeSineDeck]
    if sea_state == SINE:
        seeds = sine_seeds(split, n_seas)
        models = list(random_seas(seeds))
        _, truth = sample_series(models, n, dt)
        measured = np.stack([measure(x, s) for x, s in zip(truth, seeds)])
    else:
        seeds = sea_seeds(split, int(sea_state), n_seas)
        irr, truth, measured = sea_series(seeds, int(sea_state), n, dt)
        models = list(irr)
    origins = np.arange(max_window, n - horizon + 1, stride)
    return SeaSet(sea_state, seeds, list(models), truth, measured, origins, dt, horizon)


def rest_predicted_pad(
    hist: NDArray,
    forecast: NDArray,
    dt: float,
    rest_s: float,
    lever_arm: Sequence[float] = FLIGHT_DECK_LEVER_ARM,
) -> NDArray[np.bool_]:
    """Predicted "at rest over the next ``rest_s``" from forecast rows: roll, pitch
    and the pad's vertical speed (finite differences of the pad height at
    ``lever_arm``, from the last history row on) inside the default limits."""
    k = int(round(rest_s / dt))
    rows = np.concatenate([hist[:, -1:], forecast[:, :k]], axis=1)
    z = pad_height_from_motion(rows, lever_arm)
    vz = np.gradient(z, dt, axis=1)[:, 1:]
    return np.all(at_rest(rows[:, 1:], vz, RestCriteria()), axis=1)


def rest_truth(
    model: CompositeSineDeck,
    t_last: NDArray[np.float64],
    rest_s: float,
    lever_arm: Sequence[float] = FLIGHT_DECK_LEVER_ARM,
) -> NDArray[np.bool_]:
    """True "at rest over ``[t, t + rest_s]``" at the pad, on a 0.05 s grid."""
    fine = np.arange(0.0, rest_s + 1e-9, 0.05)
    t = t_last[:, None] + fine[None, :]
    return np.all(model_at_rest(model, t, lever_arm=lever_arm), axis=1)


def _phi_cdf(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """Standard normal CDF (erf by Abramowitz & Stegun 7.1.26, |error| < 1.5e-7)."""
    x = np.abs(z) / math.sqrt(2.0)
    t = 1.0 / (1.0 + 0.3275911 * x)
    poly = t * (
        0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429)))
    )
    erf = 1.0 - poly * np.exp(-x * x)
    return 0.5 * (1.0 + np.sign(z) * erf)


def gaussian_crps(y: NDArray, mean: NDArray, std: NDArray) -> NDArray[np.float64]:
    """CRPS of N(mean, std²) at y (Gneiting & Raftery 2007, eq. 21)."""
    z = (y - mean) / std
    pdf = np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)
    return std * (z * (2.0 * _phi_cdf(z) - 1.0) + 2.0 * pdf - 1.0 / math.sqrt(math.pi))


class PerSeaLimit:
    """The per-sea linear limit: a linear direct predictor fitted on a long record
    of the very sea it is scored on (its own statistics, ``record_s`` seconds,
    taken from ``t0`` on, far from the scored span). Unattainable in practice: no
    forecaster has a long record of the sea it meets."""

    def __init__(
        self,
        window: int,
        horizon: int,
        dt: float,
        record_s: float = 7200.0,
        ridge: float = 1e-8,
        t0: float = 1.0e5,
    ) -> None:
        self.dt, self.window, self.horizon = dt, window, horizon
        self.record_s, self.ridge, self.t0 = record_s, ridge, t0

    def for_sea(self, model: CompositeSineDeck) -> LinearDirect:
        n = int(round(self.record_s / self.dt))
        rec = model.motion(self.t0 + np.arange(n) * self.dt)[None]
        ne = NormalEquations(self.window, self.horizon, rec[0].std(axis=0))
        ne.add(rec, link_noise_std(rec) ** 2, stride=1)
        return LinearDirect(ne.solve(self.ridge), self.dt, self.window, self.horizon)


class _Scores:
    """Running sums for one forecaster on one sea set."""

    def __init__(self, horizon: int) -> None:
        self.sq = np.zeros((horizon, 3))
        self.pad_sq = np.zeros(horizon)
        self.rest = np.zeros(3)  # tp, fp, fn
        self.count = 0
        self.cover = np.zeros((len(Z_LEVELS), horizon, 3))
        self.crps = np.zeros((horizon, 3))
        self.z_sq = np.zeros((horizon, 3))
        self.dist = False

    def add(self, hist, fut, mean, std, rest_true, rest_pred, pad_true) -> None:  # noqa: ANN001
        err = mean - fut
        self.sq += (err**2).sum(axis=0)
        self.pad_sq += ((pad_height_from_motion(mean, FLIGHT_DECK_LEVER_ARM) - pad_true) ** 2).sum(
            axis=0
        )
        self.count += fut.shape[0]
        self.rest += [
            np.sum(rest_pred & rest_true),
            np.sum(rest_pred & ~rest_true),
            np.sum(~rest_pred & rest_true),
        ]
        if std is not None:
            self.dist = True
            z = np.abs(err) / std
            for i, lvl in enumerate(Z_LEVELS):
                self.cover[i] += (z <= lvl).sum(axis=0)
            self.crps += gaussian_crps(fut, mean, std).sum(axis=0)
            self.z_sq += (z * z).sum(axis=0)

    def result(
        self, sd: NDArray, pad_sd: float, leads: Sequence[float], dt: float
    ) -> dict[str, Any]:
        idx = {f"{lead:g}": int(round(lead / dt)) - 1 for lead in leads}
        nrmse = np.sqrt(self.sq / self.count) / sd
        pad = np.sqrt(self.pad_sq / self.count) / pad_sd
        tp, fp, fn = self.rest
        out: dict[str, Any] = {
            "nrmse": {k: nrmse[i].round(4).tolist() for k, i in idx.items()},
            "pad_nrmse": {k: round(float(pad[i]), 4) for k, i in idx.items()},
            "nrmse_all_leads": nrmse.round(4).tolist(),
            "rest_precision": float(tp / (tp + fp)) if tp + fp else float("nan"),
            "rest_recall": float(tp / (tp + fn)) if tp + fn else float("nan"),
        }
        if self.dist:
            cov = self.cover / self.count
            out["coverage"] = {
                f"{lvl:.3g}sigma": {k: cov[j, i].round(4).tolist() for k, i in idx.items()}
                for j, lvl in enumerate(Z_LEVELS)
            }
            out["coverage_all_leads"] = {
                f"{lvl:.3g}sigma": cov[j].round(4).tolist() for j, lvl in enumerate(Z_LEVELS)
            }
            out["crps_normalised"] = {
                k: (self.crps[i] / self.count / sd).round(4).tolist() for k, i in idx.items()
            }
            out["rms_z"] = {
                k: np.sqrt(self.z_sq[i] / self.count).round(4).tolist() for k, i in idx.items()
            }
            out["rms_z_all_leads"] = np.sqrt(self.z_sq / self.count).tolist()
        return out


def evaluate(
    forecasters: dict[str, Any],
    sea_set: SeaSet,
    leads_s: Sequence[float],
    rest_s: float = 5.0,
    progress: bool = False,
    with_distribution: bool = True,
    on_sea: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Score every forecaster on ``sea_set``. A forecaster with a ``for_sea(model)``
    method (:class:`PerSeaLimit`) is rebuilt for each sea."""
    dt, hz = sea_set.dt, sea_set.horizon
    scores = {name: _Scores(hz) for name in [*forecasters, "oracle"]}
    pad_all = []
    n_pos = 0
    desc = "sine seas" if sea_set.sea_state == SINE else f"SS{sea_set.sea_state} seas"
    for si in tqdm(range(len(sea_set.seeds)), desc=desc, disable=not progress):
        model = sea_set.models[si]
        t_last = np.asarray((sea_set.origins - 1) * dt, dtype=np.float64)
        rt = rest_truth(model, t_last, rest_s)
        n_pos += int(rt.sum())
        fut_any = sea_set.truth[si, sea_set.origins[:, None] + np.arange(hz)]
        pad_true = pad_height_from_motion(fut_any, FLIGHT_DECK_LEVER_ARM)
        pad_all.append(pad_true)
        last_true = sea_set.truth[si, sea_set.origins - 1][:, None]
        rp = rest_predicted_pad(last_true, fut_any, dt, rest_s)
        scores["oracle"].add(None, fut_any, fut_any, None, rt, rp, pad_true)
        for name, f in forecasters.items():
            fc = f.for_sea(model) if hasattr(f, "for_sea") else f
            hist, fut = sea_set.windows(si, fc.window)
            if with_distribution and hasattr(fc, "predict_distribution"):
                try:
                    mean, std = fc.predict_distribution(hist)
                except ValueError:
                    mean, std = fc.predict(hist), None
            else:
                mean, std = fc.predict(hist), None
            rp = rest_predicted_pad(hist, mean, dt, rest_s)
            scores[name].add(hist, fut, mean, std, rt, rp, pad_true)
        if on_sea is not None:
            on_sea(si)
    sd = sea_set.channel_std
    pad_sd = float(np.concatenate(pad_all).std())
    rows = {name: s.result(sd, pad_sd, leads_s, dt) for name, s in scores.items()}
    total = scores["oracle"].count
    return {
        "sea_state": sea_set.sea_state,
        "seeds": [sea_set.seeds[0], sea_set.seeds[-1]],
        "n_seas": len(sea_set.seeds),
        "windows": total,
        "channel_std": sd.tolist(),
        "pad_std_m": pad_sd,
        "rest_base_rate": n_pos / total,
        "forecasters": rows,
    }


def mean_score(row: dict[str, Any], leads: Sequence[str] = ("2", "5", "8")) -> float:
    """The validation criterion: mean NRMSE over channels and the given leads."""
    return float(np.mean([row["nrmse"][k] for k in leads]))
