"""The rest margins the scripted rules (:mod:`~agents.policies.scripted`) take by
default, and what each set was tuned for.

The margins of a rule (:class:`~agents.policies.rest_forecast.RestMargins`) depend
on the env id's version (:func:`margins_for`): the ``-v0`` ids keep the first
release's (:data:`DEFAULT_MARGINS`, :data:`LANDING_MARGINS`), the ``-v1`` ids,
irregular ones included, use :data:`V1_TIMING_MARGINS` and :data:`V1_LANDING_MARGINS`.
A forecaster may have margins of its own on an env id
(:data:`FORECASTER_MARGINS`, for an env built with that forecaster's name), and an
observation with the forecast's spread takes :data:`SPREAD_MARGIN_TABLES`.
:func:`margins_tuning` names the forecaster and env version a default was tuned for.
"""

from __future__ import annotations

import re

from agents.envinfo import EnvFacts
from agents.policies.rest_forecast import RestMargins

__all__ = [
    "DEFAULT_MARGINS",
    "FORECASTER_MARGINS",
    "LANDING_MARGINS",
    "MARGIN_TABLES",
    "SPREAD_MARGIN_TABLES",
    "SPREAD_TUNED_FORECASTER",
    "TUNED_FORECASTER",
    "V1_LANDING_MARGINS",
    "V1_TIMING_MARGINS",
    "env_version",
    "margins_for",
    "margins_tuning",
]

DEFAULT_MARGINS: dict[str, RestMargins] = {
    "reactive": RestMargins(scale=1.0),
    "forecast": RestMargins(scale=0.9, lead_s=0.25, lag_s=0.25, vz_scale=0.75),
    "oracle": RestMargins(scale=0.98, lead_s=0.15, lag_s=0.15),
}
"""Margins per rule (Timing-v0, and Landing-v0 unless :data:`LANDING_MARGINS` has one)."""
LANDING_MARGINS: dict[str, RestMargins] = {
    "forecast": RestMargins(scale=0.95, lead_s=0.15, lag_s=0.15, vz_scale=0.85),
}
"""Landing-v0 overrides. The Landing-v0 rule keeps checking the forecast during the
descent and waves off when it turns, so it can afford smaller margins than a
Timing-v0 commit, which is final. Both sets were chosen on tuning seas (evaluation
seed 77, 300 episodes per setting, shipped LSTM), never on the reported seed:
on Timing-v0 every setting tried from scale 0.85–0.9, lead/lag 0.25–0.35 s and
vz_scale 0.7–0.75 scored 94.7–95.3 %, and looser ones lost landings outside the
rest period (vz_scale 0.85: 92.0 %); on Landing-v0 the Timing-v0 margins scored
95.7 % (13 timeouts), these 98.7 % (4 timeouts), and looser ones (scale 1.0,
lead/lag 0.1 s, vz_scale 0.95) 95.0 % with 13 landings outside the rest period."""

V1_TIMING_MARGINS: dict[str, RestMargins] = {
    "reactive": RestMargins(scale=1.0),
    "forecast": RestMargins(scale=0.9, lead_s=0.3, lag_s=0.3, vz_scale=0.7),
    "oracle": RestMargins(scale=0.98, lead_s=0.3, lag_s=0.3),
}
"""Margins per rule on ``Timing-v1`` and ``TimingIrregular-v1`` (realistic sensing,
pad at the flight deck 55 m aft of G, touchdown flown through the securing time).
Chosen on Timing-v1 only (tuning seed 77, 100 episodes per setting; grid scale
0.8/0.9/0.98 × lead = lag 0.15/0.3/0.5 s with vz_scale = scale, then vz_scale
0.6/0.7 at scale 0.9/0.98, lead = lag 0.3 s; ``python -m scripts.studies.tune_margins``,
``docs/eval/v1/tuning.md``), never on seed 2026 and never on irregular seas.
``forecast``: 88 % on the tuning seas (8 outside a rest period, 4 timeouts);
every landing of the grid's best (scale 0.8, lead = lag 0.3 s: 85 %) outside a
rest period broke the pad's vertical-speed limit, so the tighter vz_scale;
scale 0.98 with vz_scale = scale let 22–34 % land outside a rest period.
``oracle``: 98 % (2 timeouts); with lead = lag 0.15 s it landed 17 % outside a
rest period, because the touchdown of the fixed descent comes up to ≈ 0.4 s
off its nominal time with the realistic sensing. ``reactive`` keeps the v0
margin (not tuned)."""
V1_LANDING_MARGINS: dict[str, RestMargins] = {
    "reactive": RestMargins(scale=1.0),
    "forecast": RestMargins(scale=0.98, lead_s=0.3, lag_s=0.3),
    "oracle": RestMargins(scale=0.98, lead_s=0.3, lag_s=0.3),
}
"""Margins per rule on ``Landing-v1`` and ``LandingIrregular-v1``, chosen on
Landing-v1 on the same grid as :data:`V1_TIMING_MARGINS` (first part only):
``forecast`` and ``oracle`` scale 0.98, lead = lag 0.3 s (94 % and 97 % on the
tuning seas). Smaller scales time out more (scale 0.8: 17–24 % timeouts for
both rules): the Landing rule waves off when the forecast turns, so looser
margins cost little, and at the flight deck the pad's vertical speed leaves
few rest periods that tighter margins accept. Scale 0.98 is the grid's edge."""

MARGIN_TABLES: dict[tuple[int, bool], dict[str, RestMargins]] = {
    (0, True): DEFAULT_MARGINS,
    (0, False): {**DEFAULT_MARGINS, **LANDING_MARGINS},
    (1, True): V1_TIMING_MARGINS,
    (1, False): V1_LANDING_MARGINS,
}
"""The margins a rule gets by default, by (env id version, Timing env?): the v0
tables for the ``-v0`` ids, the v1 tables for every ``-v1`` id (the irregular
ones included: they share the margins of their sine counterparts)."""


SPREAD_MARGIN_TABLES: dict[tuple[int, bool], dict[str, RestMargins]] = {
    (1, True): {"forecast": RestMargins(0.9, lead_s=0.3, lag_s=0.3, vz_scale=0.7, spread_z=0.5)},
}
"""The spread-aware margins, used instead of those of :data:`MARGIN_TABLES` when the
observation carries the forecast's spread (envs built with ``forecast_spread=True``):
the deck must be at rest along the mean forecast and along mean ± ``spread_z``
standard deviations. Chosen for Timing-v1 and TimingIrregular-v1 together (most
successes summed over both, tuning seed 77, 100 episodes per setting and env,
forecaster ``lstm_sea_long``; ``python -m scripts.studies.tune_margins ... --spread-zs``,
``results/forecasters/closed_loop/tuning_spread_seed77.json``), never on seed 2026:
scale 0.9/1.0 × vz_scale 0.7/0.85 × spread_z 0/0.25/0.5/1, lead = lag 0.3 s, then
spread_z 1.5. On the irregular seas every (scale, vz_scale) pair landed more with
spread_z 1 than with 0 (44–49 % against 37–42 %); on the sine seas spread_z
costs timeouts with vz_scale 0.7 (87 % at 0, 82 % at 1). spread_z 0.5 on the
frozen v1 margins scored 50 % + 84 % (134 of 200), tied with scale 1.0,
vz_scale 0.85, spread_z 1 (47 % + 87 %), which had more unsafe touchdowns;
spread_z 1.5 timed out in 5–13 % of the episodes."""


FORECASTER_MARGINS: dict[tuple[str, str], dict[str, RestMargins]] = {
    ("ShipLanding/Timing-v1", "ar_long"): {
        "forecast": RestMargins(scale=0.98, lead_s=0.3, lag_s=0.3, vz_scale=0.85),
    },
    ("ShipLanding/Timing-v1", "lstm_ar_blend"): {
        "forecast": RestMargins(scale=0.98, lead_s=0.3, lag_s=0.3, vz_scale=0.85),
    },
}
"""Margins tuned for one forecaster on one env id, by ``(env id, forecaster name)``:
used instead of :data:`MARGIN_TABLES` when the env was built with that
forecaster's name (``forecaster="ar_long"``; :attr:`EnvFacts.forecaster`) and its
observation has no spread.

``ar_long`` on ``Timing-v1``: the frozen v1 margins were tuned with the sine-trained
``lstm``, and with ``ar_long``, whose 5-s errors on the sine seas are 3.7–6.8×
smaller (NRMSE), they mostly wait: 85 % on the tuning seas, 15 timeouts and no landing
outside a rest period. Chosen on seed 77 only (100 episodes per setting; scale
0.9/0.98 × lead = lag 0.15/0.3 s × vz_scale 0.7/0.85/0.98;
``results/forecasters/closed_loop/tuning_ar_long_seed77.json``): 97 % (3 timeouts,
no failed touchdown). With lead = lag 0.15 s, 84–95 %; vz_scale 0.98 let 3–15 %
land outside a rest period. Scale 0.98 is the grid's edge. Not tuned, so not
listed: TimingIrregular-v1, where ``ar_long`` keeps the frozen margins.

``lstm_ar_blend`` on ``Timing-v1``: on the sine seas the blend all but follows
``ar_long``, and with the frozen margins it waited too (86 % on the tuning seas,
14 timeouts). Chosen on seed 77 only (100 episodes per setting; scale 0.9/0.98 ×
vz_scale 0.7/0.85 at lead = lag 0.3 s;
``results/forecasters/closed_loop/tuning_lstm_ar_blend_seed77.json``): 96 % (4
timeouts, no failed touchdown), the same setting as ``ar_long``'s. The irregular
id keeps the frozen margins."""


def env_version(env_id: str) -> int:
    """The ``-vN`` version of an env id (``ShipLanding/Landing-v1`` → 1); 0 for a
    name without one (an env built from its class, not by id)."""
    m = re.search(r"-v(\d+)$", env_id)
    return int(m.group(1)) if m else 0


def _table_version(env_id: str) -> int:
    """The version of :data:`MARGIN_TABLES` an env id uses: the newest the tables know
    up to the id's."""
    known = sorted({v for v, _ in MARGIN_TABLES})
    return max([v for v in known if v <= env_version(env_id)], default=known[0])


def margins_for(rule: str, facts: EnvFacts) -> RestMargins:
    """The default margins of ``rule`` on the env of ``facts``, from the first table
    that lists the rule: :data:`SPREAD_MARGIN_TABLES` when the observation carries
    the forecast's spread; :data:`FORECASTER_MARGINS` when it does not and the env
    was built with a forecaster's name that the table lists for its id; else
    :data:`MARGIN_TABLES` by the id's version (a newer version than the tables
    know uses the newest table) and env kind. No margins (``RestMargins()``) for
    a rule no table lists (``naive``)."""
    version = _table_version(facts.env_id)
    if facts.layout.spread:
        own = SPREAD_MARGIN_TABLES.get((version, facts.timing), {})
    else:
        own = FORECASTER_MARGINS.get((facts.env_id, facts.forecaster or ""), {})
    if rule in own:
        return own[rule]
    return MARGIN_TABLES[(version, facts.timing)].get(rule, RestMargins())


TUNED_FORECASTER = "lstm"
"""The forecaster the margins of :data:`MARGIN_TABLES` were tuned with (the shipped LSTM)."""
SPREAD_TUNED_FORECASTER = "lstm_sea_long"
"""The forecaster the margins of :data:`SPREAD_MARGIN_TABLES` were tuned with."""


def margins_tuning(rule: str, facts: EnvFacts) -> tuple[str, int]:
    """The forecaster name and env id version that :func:`margins_for` ``(rule, facts)``
    was tuned for: the forecaster's own entry of :data:`FORECASTER_MARGINS`, the
    ``lstm_sea_long`` of :data:`SPREAD_MARGIN_TABLES`, else the ``lstm`` of
    :data:`MARGIN_TABLES` on the newest version the tables know up to the env's."""
    version = _table_version(facts.env_id)
    if facts.layout.spread:
        if rule in SPREAD_MARGIN_TABLES.get((version, facts.timing), {}):
            return SPREAD_TUNED_FORECASTER, version
    elif rule in FORECASTER_MARGINS.get((facts.env_id, facts.forecaster or ""), {}):
        return str(facts.forecaster), env_version(facts.env_id)
    return TUNED_FORECASTER, version
