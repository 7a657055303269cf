"""A forecaster and a policy family added the way a user's package would add them:
one module each (``tests/plugins``) plus one registry entry. Without any other
edit they appear in ``ship-landing list``, in ``evaluate``'s help and in the
errors for a misspelt name, ``gym.make`` builds the forecaster, and
``ship-landing evaluate`` flies the policy. The fixtures take both out again."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from agents.cli import _build_parser, main
from agents.envinfo import env_facts
from agents.policies import register_policy, unregister_policy
from agents.policies.registry import PolicyEntry, make_policy, policy_entry, policy_names
from predictors import forecaster_names, load_forecaster, register_forecaster
from predictors.registry import ForecasterEntry, unregister_forecaster

PLUGINS = Path(__file__).resolve().parents[1] / "plugins"
FORECASTER = "zero_test"
POLICY = "hold_test"
POLICY_ENV = "ShipLanding/Timing-v0"


@pytest.fixture
def zero_forecaster(monkeypatch: pytest.MonkeyPatch) -> Iterator[ForecasterEntry]:
    """``zero_test``: the module ``tests/plugins/zero_forecaster.py`` plus this one entry."""
    monkeypatch.syspath_prepend(str(PLUGINS))
    before = forecaster_names(privileged=True)
    entry = register_forecaster(
        FORECASTER,
        "zero_forecaster:load_zero",
        description="the deck at rest at every lead (a test's forecaster)",
        distribution=True,
    )
    yield entry
    unregister_forecaster(FORECASTER)
    sys.modules.pop("zero_forecaster", None)
    assert forecaster_names(privileged=True) == before
    assert FORECASTER not in (load_forecaster.__doc__ or "")


@pytest.fixture
def hold_policy(monkeypatch: pytest.MonkeyPatch) -> Iterator[PolicyEntry]:
    """``hold_test``, family ``hold``: ``tests/plugins/hold_policy.py`` plus this one entry."""
    monkeypatch.syspath_prepend(str(PLUGINS))
    before = policy_names()
    entry = register_policy(
        POLICY,
        "hold_policy:build",
        family="hold",
        description="hold on station and never commit (a test's policy family)",
        suits=(POLICY_ENV,),
    )
    yield entry
    unregister_policy(POLICY)
    sys.modules.pop("hold_policy", None)
    assert policy_names() == before


def _help(command: str) -> str:
    parser = _build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return " ".join(sub.choices[command].format_help().split())  # argparse's wrapping undone


def _listed(capsys: pytest.CaptureFixture[Any]) -> str:
    assert main(["list"]) == 0
    return capsys.readouterr().out


def _error(argv: list[str], capsys: pytest.CaptureFixture[Any]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ship-landing: error:") and "\n" not in err, err
    return err


# --- the forecaster ----------------------------------------------------------------


def test_a_registered_forecaster_is_built_by_name_and_by_gym_make(
    zero_forecaster: ForecasterEntry,
) -> None:
    assert FORECASTER in forecaster_names()
    assert load_forecaster(FORECASTER).predict(np.ones((8, 3))).shape == (20, 3)
    assert f'``"{FORECASTER}"``' in (load_forecaster.__doc__ or "")
    env = gym.make("ShipLanding/Timing-v1", forecaster=FORECASTER, forecast_spread=True)
    try:
        u = env.unwrapped
        assert u.forecaster_name == FORECASTER  # type: ignore[attr-defined]
        assert u.forecast_window == 8  # type: ignore[attr-defined]
        obs, _ = env.reset(seed=0)
        obs, *_ = env.step(0)
        assert np.all(np.isfinite(obs))
    finally:
        env.close()


def test_a_misspelt_forecaster_name_suggests_the_registered_one(
    zero_forecaster: ForecasterEntry, capsys: pytest.CaptureFixture[Any]
) -> None:
    with pytest.raises(ValueError, match=f"did you mean '{FORECASTER}'"):
        gym.make("ShipLanding/Timing-v1", forecaster="zero_tset")
    with pytest.raises(ValueError, match=f"did you mean '{FORECASTER}'"):
        load_forecaster("zero_tset")
    kwargs = json.dumps({"forecaster": "zero_tset"})
    argv = ["evaluate", "--policy", "naive", "--env-kwargs", kwargs, "--episodes", "1"]
    err = _error([*argv, "--workers", "1", "--quiet"], capsys)
    assert f"forecaster: unknown forecaster 'zero_tset'; did you mean '{FORECASTER}'?" in err
    assert f"allowed: {', '.join(forecaster_names(privileged=True))}" in err


def test_a_registered_forecaster_is_in_list_and_help(
    zero_forecaster: ForecasterEntry, capsys: pytest.CaptureFixture[Any]
) -> None:
    out = _listed(capsys)
    line = next(x for x in out.splitlines() if x.split()[:1] == [FORECASTER])
    assert "mean and spread, 4 s of history (8 samples at 0.5 s)" in line
    assert zero_forecaster.description in out
    assert FORECASTER in _help("evaluate")


# --- the policy family -------------------------------------------------------------


def test_a_registered_policy_is_made_by_name(hold_policy: PolicyEntry) -> None:
    assert POLICY in policy_names()
    assert policy_entry(POLICY).family == "hold"
    env = gym.make(POLICY_ENV)
    try:
        policy = make_policy(POLICY, env)
        obs, _ = env.reset(seed=0)
        action, _ = policy.predict(obs)
        assert env.action_space.contains(action)
    finally:
        env.close()


def test_a_registered_policy_is_in_list_and_help(
    hold_policy: PolicyEntry, capsys: pytest.CaptureFixture[Any]
) -> None:
    out = _listed(capsys)
    line = next(x for x in out.splitlines() if x.split()[:1] == [POLICY])
    assert line.split()[1:] == ["hold", POLICY_ENV]
    assert hold_policy.description in out
    for command in ("evaluate", "envelope"):
        assert f"{POLICY} (on {POLICY_ENV})" in _help(command)


def test_a_misspelt_or_misplaced_registered_policy_is_an_error(
    hold_policy: PolicyEntry, capsys: pytest.CaptureFixture[Any]
) -> None:
    argv = ["--episodes", "1", "--workers", "1", "--quiet"]
    err = _error(["evaluate", "--policy", "hold_tset", *argv], capsys)
    assert f"--policy: unknown name 'hold_tset'; did you mean '{POLICY}'?" in err
    scripted = (
        "naive, reactive, forecast, oracle, lpd, window, window_margin, window_confirm, "
        "window_20min"
    )
    assert f"allowed: {scripted}, {POLICY}, " in err
    err = _error(["evaluate", "--policy", POLICY, "--env", "ShipLanding/Landing-v0", *argv], capsys)
    assert f"--policy {POLICY}: flies only on {POLICY_ENV}, not in --env" in err


def test_ship_landing_evaluate_flies_the_registered_policy_and_forecaster(
    hold_policy: PolicyEntry,
    zero_forecaster: ForecasterEntry,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[Any],
) -> None:
    out = tmp_path / "hold.json"
    argv = ["evaluate", "--policy", POLICY, "--env", POLICY_ENV, "--episodes", "1"]
    argv += ["--episode-seconds", "5", "--workers", "1", "--quiet", "--json", str(out)]
    argv += ["--env-kwargs", json.dumps({"forecaster": FORECASTER})]
    assert main(argv) == 0, capsys.readouterr().err
    assert POLICY in capsys.readouterr().out
    (result,) = json.loads(out.read_text())["results"]
    assert (result["policy"], result["env"], result["episodes"]) == (POLICY, POLICY_ENV, 1)
    assert result["success_rate"] == 0.0  # it holds until the time limit


# --- the table itself --------------------------------------------------------------


def test_the_shipped_agents_are_entries_of_their_file_family() -> None:
    from agents.policies.registry import policy_entries, shipped_policy_names

    shipped = [e for e in policy_entries() if e.path is not None]
    assert [e.name for e in shipped] == list(shipped_policy_names())
    assert {e.family for e in shipped} == {"sb3", "ensemble"}
    assert all(len(e.suits) == 1 and e.suits[0].startswith("ShipLanding/") for e in shipped)
    entry = policy_entry("ppo_timing")
    env = gym.make(entry.suits[0])
    try:
        assert type(entry.builder(env)).__name__ == "SB3Policy"
    finally:
        env.close()


def test_the_scripted_rules_are_the_scripted_family() -> None:
    from agents.policies.registry import needs_oracle_forecast, policy_entries
    from agents.policies.scripted import RULES

    scripted = [e for e in policy_entries() if e.family == "scripted"]
    # every rule, in its order, then the rules on another forecaster (window_20min)
    assert tuple(e.name for e in scripted) == (*RULES, "window_20min")
    assert all(not e.suits and e.path is None for e in scripted)
    assert [e.name for e in scripted if needs_oracle_forecast(e.name)] == ["oracle"]


@pytest.mark.parametrize(
    ("name", "kwargs", "match"),
    [
        ("forecast", {}, "already registered"),
        ("ppo_timing", {}, "already registered"),
        ("ppo_timing", {"replace": True}, "already registered"),
        ("two words", {}, "letters, digits"),
        ("fresh", {"family": ""}, "family: policy 'fresh' needs one"),
        ("fresh", {"description": ""}, "description: policy 'fresh' needs one"),
        ("fresh", {"build": "no_colon"}, "'module:function'"),
        ("fresh", {"suits": ("",)}, "suits: env ids"),
    ],
)
def test_registering_a_policy_checks_its_arguments(
    name: str, kwargs: dict[str, Any], match: str
) -> None:
    given = {"build": "m:f", "family": "f", "description": "d", **kwargs}
    with pytest.raises(ValueError, match=match):
        register_policy(name, **given)
    assert "fresh" not in policy_names()


def test_a_saved_agent_is_flown_on_the_env_its_observation_needs(tmp_path: Path) -> None:
    """``run_time_env_kwargs`` of a training record (what train_agent writes for the
    observation's forecaster and spread) reach the evaluators' gym.make; reward
    shaping and other keys do not, and a bad record names its file."""
    from agents.evaluation.run import EvalSpec, make_eval_env
    from agents.policies.registry import policy_env_kwargs

    run = tmp_path / "run"
    run.mkdir()
    (run / "model.zip").write_bytes(b"")
    need = {"forecaster": "ar_long", "forecast_spread": True}
    record = {"env_id": "ShipLanding/Landing-v2", "env_kwargs": {**need, "rest_excess_scale": 0.02}}
    (run / "train.json").write_text(json.dumps({**record, "run_time_env_kwargs": need}))
    assert policy_env_kwargs(str(run)) == need
    env = make_eval_env(EvalSpec(policy=str(run), env_id="ShipLanding/Landing-v2"))
    facts = env_facts(env)
    assert facts.forecaster == "ar_long" and facts.layout.spread
    (run / "train.json").write_text(json.dumps({**record, "run_time_env_kwargs": {"wind": None}}))
    with pytest.raises(ValueError, match=r"model\.zip: run_time_env_kwargs .* forecaster"):
        policy_env_kwargs(str(run))
    (run / "train.json").write_text(json.dumps(record))
    assert policy_env_kwargs(str(run)) == {}
