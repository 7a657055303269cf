"""Scripted descent policies for both environments.

Each policy has SB3's ``predict(obs, state=None, episode_start=None,
deterministic=True) -> (action, state)``, takes one observation or a batch
``(n_envs, obs_dim)``, and is stateless between steps (every decision is read
from the observation), so ``evaluate_policy`` and vectorised envs need no reset.

On ``Timing-v0`` the action is the decision (0 hold, 1 commit to the env's fixed
descent profile). On ``Landing-v0`` the policy flies the whole approach: it
tracks the pad laterally, holds station ``station_height_m`` above touchdown
height, and descends at ``descent_speed_mps`` relative to the pad when its rule
allows; above ``decision_height_m`` it keeps checking and climbs back to station
(a wave-off) when the rule stops allowing; below it the landing continues.

Rules:

* ``naive`` — descend at once; on the ``-v1`` Landing ids at a constant rate over
  the sea, as a plain autoland does (PX4's LAND mode sinks at ``MPC_LAND_SPEED``
  whatever is below): it neither waits for the deck nor follows its heave, so the
  deck rising into it makes hard landings (:attr:`LandingFlight.follow_deck`);
* ``reactive`` — descend when the measured deck is at rest *now*;
* ``forecast`` — descend when the forecast has the deck at rest at the predicted
  touchdown time and for the securing time after it (with safety margins);
* ``oracle`` — the forecast rule on the env built with ``forecaster="oracle"``
  (true future motion), with small margins;
* ``lpd`` — the classical quiescent-period baseline: descend when the Energy Index of
  the measured deck motion is low (:mod:`agents.policies.lpd`); no forecast;
* ``window`` — descend when the landing-window probability (the share of joint paths of
  the forecast's distribution at rest through the touchdown's securing time,
  :mod:`predictors.window`) clears :data:`WINDOW_THRESHOLD`: no margin table. Needs the
  env built with ``forecaster="ar_long", forecast_spread=True`` (what the registry's
  ``window`` entry makes).
* ``window_confirm`` — commit early, confirm late: commit when the probability clears
  the lower :data:`WINDOW_COMMIT_THRESHOLD`, then wave off (Timing-v2) when it falls
  below that, or, once the touchdown is at most :data:`WINDOW_CONFIRM_LEAD_S` away, below
  :data:`WINDOW_THRESHOLD`, while above the final-phase height: the late check reads a
  short forecast, which is sharp where the commit's long one is not. On the Landing
  ids the same two thresholds by the predicted time to touchdown (settings chosen on
  ``Timing-v2`` only). The same env.
* ``window_margin`` — the ``window`` rule with the touchdown's window widened by
  :data:`WINDOW_TIMING_MARGIN_S` before and after (the window's probability over
  ``[t − m, t + securing + m]`` for a touchdown predicted at ``t``), the allowance for
  error in the predicted touchdown time that the ``forecast`` rule's ``lead_s`` and
  ``lag_s`` make; the same env.

The margins of a rule (:class:`~agents.policies.rest_forecast.RestMargins`) come from
the tables of :mod:`~agents.policies.margins` by env id version, forecaster and spread
(:func:`margins_for`); every name of that module is importable from here too.
The ``forecast`` rule warns (:class:`UntunedMarginsWarning`, once per process for
each rule, forecaster and env version; not in the evaluation's worker processes,
whose parent built every policy first) when the env's forecaster or version is not the one
its margins were tuned for (:func:`margins_tuning`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts
from agents.policies.lpd import EnergyIndexParams, energy_index
from agents.policies.margins import (
    DEFAULT_MARGINS,
    FORECASTER_MARGINS,
    LANDING_MARGINS,
    MARGIN_TABLES,
    SPREAD_MARGIN_TABLES,
    SPREAD_TUNED_FORECASTER,
    TUNED_FORECASTER,
    V1_LANDING_MARGINS,
    V1_TIMING_MARGINS,
    env_version,
    margins_for,
    margins_tuning,
)
from agents.policies.rest_forecast import RestMargins, forecast_rest_ok
from agents.policies.window_setup import check_window_threshold, window_predictor_for
from ship_landing_env.deck.rest import at_rest, pad_vertical_velocity_from_motion
from ship_landing_env.obs import unpack_observation

__all__ = [
    "DEFAULT_MARGINS",
    "FORECASTER_MARGINS",
    "LANDING_MARGINS",
    "MARGIN_TABLES",
    "RULES",
    "SPREAD_MARGIN_TABLES",
    "SPREAD_TUNED_FORECASTER",
    "TUNED_FORECASTER",
    "V1_LANDING_MARGINS",
    "V1_TIMING_MARGINS",
    "WINDOW_RULES",
    "WINDOW_TIMING_MARGIN_S",
    "LandingFlight",
    "ScriptedPolicy",
    "window_predictor_for",
    "UntunedMarginsWarning",
    "descent_touchdown_in_s",
    "env_version",
    "landing_command",
    "landing_centred",
    "landing_touchdown_in_s",
    "margins_for",
    "margins_tuning",
]

RULES = (
    "naive", "reactive", "forecast", "oracle", "lpd", "window", "window_margin", "window_confirm"
)  # fmt: skip

WINDOW_THRESHOLD = 0.8
"""Probability of a rest window at which the ``window`` rule commits. Chosen on the
validation seed 313 on the training families (``Timing-v2``, ``wind=None``, the ship
sea of the frigate and of the destroyer, 24 episodes each:
``results/eval/v2/validation/window_threshold_frigate.json`` and ``…_destroyer.json``):
0.5 / 0.65 / 0.8 / 0.9 landed 45 / 42 / 48 / 47 of 48 (0.9 timed out once)."""

STATION_HEIGHT_TOL_M = 0.2
"""Timing-v2: largest height error on station from which the rules commit (m)."""
STATION_SPEED_TOL_MPS = 0.3
"""Timing-v2: largest vertical speed relative to the pad from which the rules commit
(m/s). With :data:`STATION_HEIGHT_TOL_M`, chosen on the validation seed (313): on its
seas, commits in the first seconds of an episode, before the UAV had settled over the
moving pad, touched down up to 1.5 s off the schedule."""


WINDOW_TIMING_MARGIN_S = 0.3
"""Seconds the ``window_margin`` rule widens the touchdown's window by, before and
after. Chosen on validation seas (see ``docs/forecasting/window.md``, "The timing
margin")."""

WINDOW_COMMIT_THRESHOLD = 0.5
"""Probability at which the ``window_confirm`` rule commits. With
:data:`WINDOW_CONFIRM_LEAD_S`, chosen on the validation seed 313 (``Timing-v2``,
``wind=None``, the frigate's and the destroyer's ship sea, 60-s episodes, 48 each) over
commit 0.35 / 0.5 × confirm from 2 / 2.5 / 3 s: 82 / 85, 81 / 87, 80 / 81 of 96
(``window`` at 0.8: 83); see ``docs/forecasting/window.md``, "Commit early, confirm
late"."""
WINDOW_CONFIRM_LEAD_S = 2.5
"""Seconds before the predicted touchdown from which ``window_confirm`` asks
:data:`WINDOW_THRESHOLD` of the window's probability to continue."""

WINDOW_RULES = ("window", "window_margin", "window_confirm")
"""The rules that read the landing-window probability."""

FORECAST_RULES = ("forecast",)
"""The rules whose margins depend on the forecaster (``oracle`` runs on the true
future motion, ``reactive`` reads no forecast, ``naive`` has no margins)."""
_WARNED: set[tuple[str, str, int]] = set()


class UntunedMarginsWarning(UserWarning):
    """A rule's default margins were tuned for another forecaster or env version."""


def _warn_if_untuned(rule: str, facts: EnvFacts) -> None:
    """One ``UserWarning`` per process and (rule, forecaster, env version) when the
    default margins of ``rule`` were tuned for another forecaster or env version
    than the env's (nothing for a forecaster instance: its name is unknown)."""
    version = env_version(facts.env_id)
    if rule not in FORECAST_RULES or facts.forecaster is None:
        return
    tuned, tuned_version = margins_tuning(rule, facts)
    key = (rule, facts.forecaster, version)
    if (tuned, tuned_version) == (facts.forecaster, version) or key in _WARNED:
        return
    _WARNED.add(key)
    not_for = []
    if tuned != facts.forecaster:
        not_for.append(f"for {facts.forecaster!r}")
    if tuned_version != version:
        not_for.append(f"on -v{version} (none were tuned there)")
    warnings.warn(
        f"{rule} rule on {facts.env_id}: its margins were tuned for forecaster {tuned!r} on "
        f"the -v{tuned_version} ids, not {' nor '.join(not_for)}; untuned margins may wait "
        "too long (timeouts) or too little (landings outside a rest period): "
        "python -m scripts.studies.tune_margins tunes them, and ScriptedPolicy takes margins=",
        UntunedMarginsWarning,
        stacklevel=3,
    )


@dataclass(frozen=True)
class LandingFlight:
    """How the scripted policies fly Landing-v0 (SI)."""

    station_height_m: float = 3.0
    """Hold height above touchdown height while waiting."""
    descent_speed_mps: float = 1.0
    """Sink rate relative to the pad while descending."""
    decision_height_m: float = 1.0
    """Below this height above touchdown the descent always continues."""
    lateral_gain: float = 0.8
    """Horizontal velocity command per metre of pad offset (1/s)."""
    max_lateral_speed_mps: float = 2.0
    lateral_ok_m: float = 0.35
    """Descend only while the pad offset is below this (m)."""
    height_gain: float = 1.0
    """Vertical velocity command per metre of station-height error (1/s)."""
    yaw_gain: float = 1.0
    steady_sink_ratio: float = 0.95
    """Steady sink rate relative to the pad as a fraction of the commanded one
    (the velocity loop settles ≈ 5 % short); see :func:`landing_touchdown_in_s`."""
    velocity_lag_s: float = 0.60
    """Time constant of the sink-rate response to a descent command (s)."""
    touchdown_offset_s: float = -0.06
    """Constant term of the touchdown-time model (s)."""
    follow_deck: bool = True
    """Descend at ``descent_speed_mps`` relative to the pad (deck-motion compensation,
    every rule on v0 and all but ``naive`` on v1). False: relative to the sea, by
    subtracting the pad's vertical speed computed from the measured ship motion
    (obs 12–17) from the command, so the sink rate relative to the deck is
    ``descent_speed_mps`` plus the pad's rise."""


class ScriptedPolicy:
    """One scripted rule on one environment (see the module docstring)."""

    def __init__(
        self,
        rule: str,
        facts: EnvFacts,
        margins: RestMargins | None = None,
        flight: LandingFlight | None = None,
        lpd: EnergyIndexParams | None = None,
        window_threshold: float = WINDOW_THRESHOLD,
        timing_margin_s: float | None = None,
        commit_threshold: float | None = None,
        confirm_lead_s: float = WINDOW_CONFIRM_LEAD_S,
    ) -> None:
        if rule not in RULES:
            raise ValueError(f"rule: unknown scripted policy {rule!r}; allowed: {', '.join(RULES)}")
        self.rule = rule
        self.facts = facts
        if margins is None:
            _warn_if_untuned(rule, facts)
        self.margins = margins or margins_for(rule, facts)
        if self.margins.spread_z > 0 and not facts.layout.spread:
            raise ValueError(
                f"margins.spread_z = {self.margins.spread_z:g} reads the forecast's spread, which "
                f"{facts.env_id}'s observation lacks: build it with forecast_spread=True"
            )
        if flight is None:
            plain = rule == "naive" and env_version(facts.env_id) >= 1
            flight = LandingFlight(follow_deck=not plain)
        self.flight = flight
        self.lpd = lpd or EnergyIndexParams()
        """The ``lpd`` rule's periods and threshold (read by no other rule)."""
        self.window_threshold = check_window_threshold(window_threshold)
        self._window: Any = None
        if commit_threshold is not None and rule != "window_confirm":
            raise ValueError(
                f"commit_threshold: only the window_confirm rule takes one, not {rule}"
            )
        self.commit_threshold = self.window_threshold
        """The probability a commit needs (``window_confirm``: below the confirmation's)."""
        if rule == "window_confirm":
            self.commit_threshold = check_window_threshold(
                WINDOW_COMMIT_THRESHOLD if commit_threshold is None else commit_threshold,
                "commit_threshold",
            )
        self.confirm_lead_s = float(confirm_lead_s)
        if not (math.isfinite(self.confirm_lead_s) and 0.0 <= self.confirm_lead_s <= 20.0):
            raise ValueError(f"confirm_lead_s: seconds in [0, 20], got {confirm_lead_s!r}")
        self._timing_margin_s = check_timing_margin(rule, timing_margin_s)
        """The ``window_margin`` rule's widening of the window, before and after (s)."""
        if rule in WINDOW_RULES:
            self._window = window_predictor_for(facts, rule, 2.0 * self._timing_margin_s)

    def __repr__(self) -> str:
        return f"ScriptedPolicy({self.rule!r}, env={self.facts.env_id!r})"

    def reset(self) -> None:
        """Nothing to reset: the policy is stateless."""

    # --- SB3 interface ---------------------------------------------------------
    def predict(
        self,
        observation: NDArray[np.floating] | Any,
        state: tuple[NDArray[Any], ...] | None = None,
        episode_start: NDArray[np.bool_] | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], tuple[NDArray[Any], ...] | None]:
        obs = np.asarray(observation)  # unpack_observation reads each row in float64
        batched = obs.ndim == 2
        rows = obs if batched else obs[None]
        acts = np.stack([self._act(row) for row in rows])
        return (acts if batched else acts[0]), state

    # --- decisions ------------------------------------------------------------
    def _act(self, row: NDArray[np.float64]) -> NDArray[Any]:
        return self.act_and_decide(row)[0]

    def act_and_decide(self, row: NDArray[np.floating]) -> tuple[NDArray[Any], int]:
        """The action on one raw observation and the decision it came from (the
        rule's test evaluated once): on the Timing ids both are the decision."""
        action, decision, _ = self.act_decide_descend(row)
        return action, decision

    def act_decide_descend(self, row: NDArray[np.floating]) -> tuple[NDArray[Any], int, bool]:
        """:meth:`act_and_decide` and whether the action is the descent branch of
        :func:`landing_command` (a commit, or the descent that follows one below the
        decision height); on the Timing ids, whether the decision is 1."""
        o = unpack_observation(row, self.facts.layout)  # in float64
        decision = self._decision(o)
        if self.facts.timing:
            return np.asarray(decision, dtype=np.int64), decision, decision == 1
        descends = landing_descends(o, self.facts, self.flight, decision == 1)
        return landing_command(o, self.facts, self.flight, descends), decision, descends

    def decide(self, row: NDArray[np.floating]) -> int:
        """The rule's decision on one raw observation: 1 commit/descend, 0 hold
        (the action of the decision wrappers in :mod:`agents.features.decisions`)."""
        return self._decision(unpack_observation(row, self.facts.layout))

    def _decision(self, o: Any) -> int:
        if self.facts.timing:
            if o.committed:
                return 2 if self._waves_off(o) else 1
            if not self._on_station(o):
                return 0
            duration = self.facts.descent_duration_s  # the fixed profile
            return int(self.allows_landing(o, duration, self.commit_threshold))
        if not landing_centred(o, self.flight):
            return 0
        touchdown_in = descent_touchdown_in_s(o, self.facts, self.flight)
        return int(self.allows_landing(o, touchdown_in, self._threshold_at(touchdown_in)))

    def _on_station(self, o: Any) -> bool:
        """Timing-v2: commit only from a steady hover on station (height within
        :data:`STATION_HEIGHT_TOL_M` of the hold height, vertical speed relative to the
        pad within :data:`STATION_SPEED_TOL_MPS`), as a landing officer clears an
        aircraft that is stable over the spot: the scheduled descent then touches down
        on time. Always true on the ids without a wave-off."""
        f = self.facts
        if f.wave_off_height_m <= 0.0 or self.rule == "naive":
            return True
        dz = float(o.pos_rel_pad_m[2]) - f.hold_height_m
        return abs(dz) <= STATION_HEIGHT_TOL_M and abs(float(o.vel_rel_pad_mps[2])) <= (
            STATION_SPEED_TOL_MPS
        )

    def _waves_off(self, o: Any) -> bool:
        """Timing-v2 (``facts.wave_off_height_m`` > 0): the ``forecast`` and ``oracle``
        rules abort a descent whose touchdown, ``descent_duration_s`` after the
        commit, the forecast no longer allows, while the gear is still above the
        final-phase height; below it the descent always continues."""
        f = self.facts
        if f.wave_off_height_m <= 0.0 or self.rule not in ("forecast", "oracle", *WINDOW_RULES):
            return False
        if float(o.pos_rel_pad_m[2]) - f.touchdown_height_m <= f.wave_off_height_m:
            return False
        remaining = max(f.descent_duration_s - float(o.descent_elapsed_s), 0.0)
        return not self.allows_landing(o, remaining, self._threshold_at(remaining))

    def _threshold_at(self, touchdown_in_s: float) -> float | None:
        """The window probability a descent needs with the touchdown ``touchdown_in_s``
        away: :attr:`commit_threshold` until ``confirm_lead_s`` before it, then the
        confirmation's (``None``: :attr:`window_threshold`); one threshold for ``window``."""
        return None if touchdown_in_s <= self.confirm_lead_s else self.commit_threshold

    def allows_landing(self, o: Any, touchdown_in_s: float, threshold: float | None = None) -> bool:
        """Whether the rule lets a touchdown happen ``touchdown_in_s`` from now (the
        window rules: at ``threshold``, default :attr:`window_threshold`)."""
        if self.rule == "naive":
            return True
        f = self.facts
        if self.rule == "reactive":
            return self._at_rest_now(o)
        if self.rule == "lpd":
            index = energy_index(
                o.deck_measured, o.deck_rates_measured, f.lever_arm, f.criteria, self.lpd
            )
            return index <= self.lpd.threshold
        if self.rule in WINDOW_RULES:
            early = touchdown_in_s - self._timing_margin_s
            lead = (early if early > 0.0 else 0.0) + float(o.forecast_age_s)
            p = self._window.probability_from_distribution(o.forecast, o.forecast_std, lead)
            return bool(p >= (self.window_threshold if threshold is None else threshold))
        if f.layout.horizon == 0:
            raise ValueError(f"{self.rule}: the env has no forecast in its observation")
        return bool(
            forecast_rest_ok(
                o.forecast,
                f.forecast_dt_s,
                touchdown_in_s,
                f.criteria,
                f.lever_arm,
                self.margins,
                o.forecast_age_s,
                o.forecast_std,
            )
        )

    def _at_rest_now(self, o: Any) -> bool:
        """The measured deck at rest now (the rest criteria, scaled by the margin)."""
        f = self.facts
        vz = pad_vertical_velocity_from_motion(o.deck_measured, o.deck_rates_measured, f.lever_arm)
        return bool(at_rest(o.deck_measured, vz, f.criteria, self.margins.scale))


def check_timing_margin(rule: str, value: Any) -> float:
    """The ``window_margin`` rule's timing margin: ``None`` for its default
    :data:`WINDOW_TIMING_MARGIN_S`, else seconds in [0, 2]; 0 for every other rule, which
    takes none (``ValueError`` naming ``timing_margin_s``)."""
    if rule != "window_margin":
        if value is not None:
            raise ValueError(f"timing_margin_s: only the window_margin rule takes one, not {rule}")
        return 0.0
    if value is None:
        return WINDOW_TIMING_MARGIN_S
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"timing_margin_s: seconds in [0, 2], got {value!r}")
    if not (math.isfinite(value) and 0.0 <= value <= 2.0):
        raise ValueError(f"timing_margin_s: seconds in [0, 2], got {value!r}")
    return float(value)


def descent_touchdown_in_s(o: Any, facts: EnvFacts, flight: LandingFlight | None = None) -> float:
    """Seconds to touchdown of a descent commanded now: the env's fixed descent on
    Timing-v0, :func:`landing_touchdown_in_s` (with ``flight``, default
    :class:`LandingFlight`) on Landing-v0."""
    if facts.timing:
        return facts.descent_duration_s
    return landing_touchdown_in_s(o, facts, flight or LandingFlight())


def landing_touchdown_in_s(o: Any, facts: EnvFacts, flight: LandingFlight) -> float:
    """Seconds from now to touchdown if the descent is commanded now (Landing-v0).

    The inner controller's velocity loop (gain 1.5/s) makes the sink rate rise
    towards the commanded ``v`` roughly as a first-order lag and settle a little
    short of it, so from height ``h`` at current sink rate ``w`` (relative to the
    pad) the gear touches after ``h / (r·v) + lag · (1 − w / v) + offset``.
    Calibrated by least squares on every step of the final descent of 27
    forecast-policy touchdowns (Landing-v0, sea_state_5, seeds 1000–1029, 2,853
    steps, h 0–3 m, w −1.2 to +0.95 m/s): r = 0.95, lag = 0.60 s, offset = −0.06 s;
    error mean 0.00 s, sd 0.025 s, max 0.13 s. The former ``h / v`` came 0.40 s
    early (sd 0.17) above 2.5 m — 0.73 s (sd 0.04, 0.67–0.84) at the commit from
    station, 3 m, w ≈ 0 — and 0.15 s early (sd 0.20, max 1.45) overall."""
    fl = flight
    height = max(float(o.pos_rel_pad_m[2]) - facts.touchdown_height_m, 0.0)
    sink = -float(o.vel_rel_pad_mps[2])
    v = fl.descent_speed_mps
    lag = fl.velocity_lag_s * (1.0 - sink / v) + fl.touchdown_offset_s
    return max(height / (fl.steady_sink_ratio * v) + lag, 0.0)


def landing_centred(o: Any, flight: LandingFlight) -> bool:
    """Whether the UAV is close enough over the pad to descend."""
    dx, dy, _ = o.pos_rel_pad_m
    return math.hypot(dx, dy) <= flight.lateral_ok_m


def landing_descends(o: Any, facts: EnvFacts, flight: LandingFlight, descend: bool) -> bool:
    """Whether :func:`landing_command` descends: when told to, or always once centred
    below the decision height (a descent under way is not called back)."""
    height = o.pos_rel_pad_m[2] - facts.touchdown_height_m
    return descend or (height <= flight.decision_height_m and landing_centred(o, flight))


def landing_command(
    o: Any, facts: EnvFacts, flight: LandingFlight, descend: bool
) -> NDArray[np.float32]:
    """Landing-v0 action: track the pad laterally, then descend at
    ``flight.descent_speed_mps`` (when ``descend``, or always once centred below
    the decision height) or hold/climb back to the station height."""
    fl = flight
    dx, dy, dz = o.pos_rel_pad_m
    height = dz - facts.touchdown_height_m
    vx, vy = -fl.lateral_gain * dx, -fl.lateral_gain * dy
    lat = math.hypot(vx, vy)
    if lat > fl.max_lateral_speed_mps:
        vx, vy = vx * fl.max_lateral_speed_mps / lat, vy * fl.max_lateral_speed_mps / lat
    if landing_descends(o, facts, flight, descend):
        vz = -fl.descent_speed_mps
        if not fl.follow_deck:
            vz -= float(
                pad_vertical_velocity_from_motion(
                    o.deck_measured, o.deck_rates_measured, facts.lever_arm
                )
            )
    else:
        vz = fl.height_gain * (fl.station_height_m - height)
    yaw_rate = -fl.yaw_gain * o.attitude_rad[2]
    return facts.scale_velocity_command(vx, vy, vz, yaw_rate)
