"""The ``forecast`` rule says, once, when its margins were tuned for another
forecaster or env version than the env's (``agents.policies.scripted``)."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import agents.policies.scripted as scripted
import ship_landing_env  # noqa: F401  (registers the ids)
from agents.envinfo import env_facts
from agents.policies.registry import make_policy
from agents.policies.rest_forecast import RestMargins


@pytest.fixture(autouse=True)
def fresh_process(monkeypatch: pytest.MonkeyPatch) -> None:
    """As in a new process: no warning given yet."""
    monkeypatch.setattr(scripted, "_WARNED", set())


def _env(env_id: str, **kwargs: Any) -> Iterator[Any]:
    env = gym.make(env_id, episode_seconds=5.0, **kwargs)
    try:
        yield env
    finally:
        env.close()


def _warnings(env_id: str, rule: str = "forecast", **kwargs: Any) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for env in _env(env_id, **kwargs):
            make_policy(rule, env)
    return [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def test_a_forecaster_the_margins_were_not_tuned_for_is_named_once() -> None:
    got = _warnings("ShipLanding/Landing-v0", forecaster="lstm_ar_blend")
    assert got == [
        "forecast rule on ShipLanding/Landing-v0: its margins were tuned for forecaster "
        "'lstm' on the -v0 ids, not for 'lstm_ar_blend'; untuned margins may wait too long "
        "(timeouts) or too little (landings outside a rest period): python -m "
        "scripts.studies.tune_margins tunes them, and ScriptedPolicy takes margins="
    ]
    # once per (rule, forecaster, env version)
    assert _warnings("ShipLanding/Landing-v0", forecaster="lstm_ar_blend") == []
    assert _warnings("ShipLanding/Timing-v0", forecaster="lstm_ar_blend") == []
    (other,) = _warnings("ShipLanding/Landing-v1", forecaster="lstm_ar_blend")
    assert "tuned for forecaster 'lstm' on the -v1 ids, not for 'lstm_ar_blend'" in other


def test_a_newer_env_version_than_the_tuning_is_named() -> None:
    (got,) = _warnings("ShipLanding/Timing-v2", forecaster="lstm")
    assert "tuned for forecaster 'lstm' on the -v1 ids, not on -v2 (none were tuned there)" in got


@pytest.mark.parametrize(
    ("env_id", "rule", "kwargs"),
    [
        ("ShipLanding/Timing-v0", "forecast", {"forecaster": "lstm"}),  # the tuning forecaster
        ("ShipLanding/Timing-v1", "forecast", {"forecaster": "lstm_ar_blend"}),  # its own
        ("ShipLanding/Timing-v1", "forecast", {"forecaster": "lstm_sea_long",
                                               "forecast_spread": True}),
        ("ShipLanding/Landing-v0", "reactive", {"forecaster": "lstm_ar_blend"}),  # no forecast
        ("ShipLanding/Timing-v2", "oracle", {"forecaster": "oracle"}),  # the true motion
    ],
)  # fmt: skip
def test_no_warning_where_the_margins_were_tuned(
    env_id: str, rule: str, kwargs: dict[str, Any]
) -> None:
    assert _warnings(env_id, rule, **kwargs) == []


def test_margins_given_by_the_caller_give_no_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        for env in _env("ShipLanding/Landing-v0", forecaster="lstm_ar_blend"):
            policy = scripted.ScriptedPolicy("forecast", env_facts(env), margins=RestMargins())
            assert policy.margins == RestMargins()


def test_an_evaluation_with_workers_warns_once() -> None:
    """The parent builds every policy before the first episode and warns; its worker
    processes stay quiet, so the user reads the warning once, not once per worker."""
    code = (
        "from agents._entry import main\n"
        "raise SystemExit(main(['evaluate', '--policy', 'forecast', '--env',\n"
        "    'ShipLanding/Timing-v2', '--episodes', '2', '--workers', '2',\n"
        "    '--episode-seconds', '3', '--quiet']))\n"
    )
    env = {**os.environ, "PYTHONWARNINGS": "default"}
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600
    )
    assert res.returncode == 0, res.stderr
    # the command prints the package's notes as one line each (agents.cli._warnings)
    assert res.stderr.count("ship-landing: note: forecast rule on ShipLanding/Timing-v2") == 1


def test_the_warning_is_its_own_class_names_both_reasons_and_points_at_the_caller() -> None:
    for env in _env("ShipLanding/Timing-v2", forecaster="lstm_ar_blend"):
        facts = env_facts(env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scripted.ScriptedPolicy("forecast", facts)
    (w,) = caught
    assert w.category is scripted.UntunedMarginsWarning
    # the line that built the policy, not the package's (when mutmut runs this test, its
    # trampoline sits between that line and the policy)
    assert Path(w.filename).name in (Path(__file__).name, "trampoline.py"), w.filename
    assert "tuned for forecaster 'lstm' on the -v1 ids, not for 'lstm_ar_blend' nor on -v2 " in str(
        w.message
    )
