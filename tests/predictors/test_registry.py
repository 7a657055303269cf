"""The forecaster registry (predictors.registry) says what its forecasters are: each
entry's capabilities are those of the object it builds, the names in the
messages, docstrings and the margin tables are its names, and registering checks
what it is given."""

from __future__ import annotations

import subprocess
import sys

import pytest

from predictors import OracleForecaster, forecaster_names, load_forecaster
from predictors.registry import (
    LONG_HISTORY_S,
    forecaster_entries,
    forecaster_entry,
    register_forecaster,
    unregister_forecaster,
)


def test_the_table_names_the_shipped_forecasters_in_their_order() -> None:
    assert forecaster_names()[:4] == ("lstm", "ar", "persistence", "linear")
    assert forecaster_names(privileged=True) == (*forecaster_names(), "oracle")
    assert [e.name for e in forecaster_entries(privileged=True) if e.privileged] == ["oracle"]


@pytest.mark.parametrize("name", forecaster_names())
def test_each_entry_says_what_its_forecaster_gives(name: str) -> None:
    entry = forecaster_entry(name)
    f = load_forecaster(name)
    spread = callable(getattr(f, "predict_distribution", None))
    spread = spread and getattr(f, "gaussian", True) is not False  # the LSTM's head
    assert entry.distribution == spread, name
    assert entry.long_history == (f.window * f.dt > LONG_HISTORY_S), name
    assert not entry.needs_torch and not entry.privileged
    assert set(entry.defaults) <= set(entry.keywords())
    assert entry.description and "\n" not in entry.description


def test_the_oracle_is_built_by_the_environment_only() -> None:
    entry = forecaster_entry("oracle")
    assert entry.privileged and isinstance(entry.builder(), OracleForecaster)
    with pytest.raises(ValueError, match=r"only the environment builds it: gym\.make"):
        load_forecaster("oracle")


def test_building_the_shipped_forecasters_imports_no_torch() -> None:
    code = (
        "import sys\n"
        "from predictors import forecaster_names, load_forecaster\n"
        "for name in forecaster_names():\n"
        "    load_forecaster(name)\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr


def test_the_docstring_and_the_spread_message_name_every_entry() -> None:
    from ship_landing_env.envs.deck_observer import spread_forecaster_text

    doc = load_forecaster.__doc__ or ""
    for entry in forecaster_entries(privileged=True):
        assert f'``"{entry.name}"``: {entry.description}' in doc
    spread = [e.name for e in forecaster_entries() if e.distribution]
    assert spread_forecaster_text() == f"{', '.join(spread[:-1])} and {spread[-1]}"


def test_the_landing_docstring_lists_the_registered_names() -> None:
    import ship_landing_env.envs.landing as landing

    doc = " ".join((landing.LandingEnv.__doc__ or "").split())
    names = ", ".join(f"``{n}``" for n in forecaster_names())
    assert f"The names: {names}." in doc
    assert "{forecaster_names}" not in doc and "{spread_forecasters}" not in doc


def test_the_margin_tables_name_registered_forecasters() -> None:
    from agents.policies import scripted

    named = {name for _, name in scripted.FORECASTER_MARGINS}
    named |= {scripted.TUNED_FORECASTER, scripted.SPREAD_TUNED_FORECASTER}
    assert named <= set(forecaster_names())


def test_the_environments_default_forecaster_is_registered() -> None:
    import gymnasium as gym

    import ship_landing_env
    from ship_landing_env.envs.config import DEFAULT_FORECASTER

    named = {DEFAULT_FORECASTER}
    named |= {
        gym.spec(i).kwargs.get("forecaster", DEFAULT_FORECASTER) for i in ship_landing_env.ENV_IDS
    }
    assert named <= set(forecaster_names())


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (("lstm", "predictors.lstm:load_lstm"), {"description": "x"}, "already registered"),
        (("bad name", "m:f"), {"description": "x"}, "letters, digits and _"),
        (("fresh", "no_colon"), {"description": "x"}, "'module:function'"),
        (("fresh", 3), {"description": "x"}, "a callable"),
        (("fresh", "m:f"), {"description": " "}, "one-line description"),
    ],
)
def test_registering_checks_its_arguments(args: tuple, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        register_forecaster(*args, **kwargs)
    assert "fresh" not in forecaster_names()


def test_a_callable_builder_and_replace() -> None:
    from predictors import Persistence

    before = forecaster_names()
    try:
        register_forecaster("hold_still", Persistence, description="persistence again")
        assert isinstance(load_forecaster("hold_still", window=4), Persistence)
        with pytest.raises(ValueError, match="unknown keyword"):
            load_forecaster("hold_still", order=3)
        register_forecaster("hold_still", Persistence, description="again", replace=True)
        assert forecaster_entry("hold_still").description == "again"
    finally:
        unregister_forecaster("hold_still")
    assert forecaster_names() == before
