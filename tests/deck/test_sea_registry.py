"""The sea registry is the one list of seas: a sea added by its module and one
registry line is flown by ``gym.make``, listed by ``ship-landing list``, named in the
CLI's help and suggested for a misspelt name, with no other edit; and the docs, the
README and the docstrings that name seas agree with the registry."""

from __future__ import annotations

import importlib.util
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from agents.cli import main
from agents.cli.listing import seas_markdown
from ship_landing_env.deck import (
    CompositeSineDeck,
    SeaEntry,
    deck_model,
    preset_names,
    random_seas,
    register_sea,
    sea_entries,
    seas_taking,
    unregister_sea,
)
from ship_landing_env.deck.registry import default_env_ids, suited_env_ids

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ("knox", "sea_state_5_paper", "sea_state_5", "irregular", "ship_sea")


def _swell_module() -> ModuleType:
    path = Path(__file__).with_name("swell_sea.py")
    spec = importlib.util.spec_from_file_location("swell_sea", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@contextmanager
def _swell_registered() -> Iterator[SeaEntry]:
    """The sea of ``swell_sea.py`` in the registry (its one registry line), removed after."""
    module = _swell_module()
    entry = register_sea(
        SeaEntry(
            "swell",
            module.swell_deck,
            family="sine",
            description="one long swell (a test's sea)",
            options=("period_s", "height_m"),
            versions=("v1", "v2"),
        )
    )
    try:
        yield entry
    finally:
        unregister_sea("swell")


@pytest.fixture
def swell() -> Iterator[SeaEntry]:
    with _swell_registered() as entry:
        yield entry


def test_the_shipped_seas_and_only_they_are_registered() -> None:
    assert preset_names() == SHIPPED
    assert random_seas() == ("sea_state_5", "irregular", "ship_sea")
    assert seas_taking("sea_state") == ("irregular", "ship_sea")


def test_a_registered_sea_is_flown_by_gym_make(swell: SeaEntry) -> None:
    env = gym.make("ShipLanding/Timing-v1", sea="swell", sea_options={"period_s": 10.0})
    try:
        env.reset(seed=3)
        model = env.unwrapped.model  # type: ignore[attr-defined]
        assert isinstance(model, CompositeSineDeck) and model.name == "swell 10 s"
        assert model.heave[0, 1] == pytest.approx(2 * np.pi / 10.0)
        env.step(0)
        first = model.heave[0, 2]
        env.reset(seed=4)  # a random sea: every reset draws its phases anew
        assert env.unwrapped.model.heave[0, 2] != first  # type: ignore[attr-defined]
    finally:
        env.close()
    plain = gym.make("ShipLanding/Timing-v1", sea="swell")
    plain.close()


def test_a_registered_sea_takes_its_options_and_amplitude_scale(swell: SeaEntry) -> None:
    full = deck_model("swell", rng=1, height_m=1.0)
    half = deck_model("swell", rng=1, height_m=1.0, amplitude_scale=0.5)
    assert half.heave[0] == pytest.approx(full.heave[0] * np.array([0.5, 1.0, 1.0]))
    with pytest.raises(ValueError, match="period_s: must be a number in"):
        gym.make("ShipLanding/Timing-v1", sea="swell", sea_options={"period_s": 1.0})
    with pytest.raises(ValueError) as err:
        gym.make("ShipLanding/Timing-v1", sea="swell", sea_options={"sea_state": 5})
    assert str(err.value).startswith(
        "sea_options: unknown key 'sea_state' for sea 'swell' "
        "(allowed: period_s, height_m, amplitude_scale)"
    )
    with pytest.raises(ValueError, match="""'period_s' is an option of sea="swell\""""):
        deck_model("knox", period_s=9.0)


def test_a_misspelt_name_suggests_the_registered_sea(
    swell: SeaEntry, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(ValueError, match=r"sea: unknown 'swel'; did you mean 'swell'\?"):
        gym.make("ShipLanding/Timing-v1", sea="swel")
    with pytest.raises(ValueError, match=r"name: unknown deck model 'swel'; did you mean 'swell'"):
        deck_model("swel")
    assert main(["evaluate", "--policy", "naive", "--sea", "swel"]) == 2
    err = capsys.readouterr().err
    assert "--sea: unknown sea 'swel'; did you mean 'swell'?" in err
    assert "allowed: " + ", ".join((*SHIPPED, "swell")) in err


def test_a_registered_sea_is_listed_and_in_the_help(
    swell: SeaEntry, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    seas = out[out.index("\nSeas (") :]
    assert re.search(r"\n  swell +sine, random per episode: one long swell \(a test's sea\)", seas)
    assert "sea_options: period_s, height_m, amplitude_scale" in seas
    assert "suits the -v1, -v2 ids" in seas
    assert "| `swell` | sine | every reset |" in seas_markdown()
    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "sea_state_5, irregular, ship_sea, swell (random per episode)" in help_text


def test_registration_is_undone() -> None:
    with _swell_registered():
        assert preset_names() == (*SHIPPED, "swell")
    assert preset_names() == SHIPPED
    with pytest.raises(ValueError, match="sea: unknown 'swell'"):
        gym.make("ShipLanding/Timing-v1", sea="swell")


def test_a_name_is_registered_once() -> None:
    entry = sea_entries()[0]
    with pytest.raises(ValueError, match="name: a sea 'knox' is registered already"):
        register_sea(entry)
    assert register_sea(entry, replace=True) is entry
    assert preset_names() == SHIPPED


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"name": "Swell"}, "name: lower case letters"),
        ({"builder": "no colon"}, "builder: expected 'module:attribute'"),
        ({"builder": 3}, "builder: expected a callable"),
        ({"options": ("amplitude_scale",)}, "options: key names besides 'amplitude_scale'"),
        ({"versions": ("v9",)}, "versions: some of v0, v1, v2"),
        ({"description": ""}, "description: expected a non-empty string"),
    ],
)
def test_a_bad_entry_is_refused(kwargs: dict[str, Any], message: str) -> None:
    fields: dict[str, Any] = {
        "name": "swell",
        "builder": _swell_module().swell_deck,
        "family": "sine",
        "description": "one long swell",
        **kwargs,
    }
    with pytest.raises(ValueError, match=re.escape(message)):
        SeaEntry(**fields)


def test_the_ids_and_versions_each_sea_suits() -> None:
    assert default_env_ids("ship_sea") == (
        "ShipLanding/LandingIrregular-v2",
        "ShipLanding/TimingIrregular-v2",
    )
    assert default_env_ids("knox") == ()
    assert len(default_env_ids("sea_state_5")) == 6
    assert suited_env_ids("irregular") == tuple(
        i for i in ship_landing_env.ENV_IDS if not i.endswith("-v0")
    )
    registered = {gym.spec(i).kwargs.get("sea", "sea_state_5") for i in ship_landing_env.ENV_IDS}
    assert registered <= set(preset_names())
    for env_id in ship_landing_env.ENV_IDS:  # every id's own sea suits it
        assert env_id in suited_env_ids(gym.spec(env_id).kwargs.get("sea", "sea_state_5"))


def test_the_default_sea_is_the_envs_default() -> None:
    import inspect

    from ship_landing_env.deck import DEFAULT_SEA
    from ship_landing_env.envs.base import ShipLandingBase

    default = inspect.signature(ShipLandingBase.__init__).parameters["sea"].default
    assert default == DEFAULT_SEA


def test_amplitude_scale_scales_the_two_column_presets() -> None:
    for name in ("knox", "sea_state_5_paper"):
        full, half = deck_model(name), deck_model(name, amplitude_scale=0.5)
        assert half.name == name
        for ch in ("heave", "pitch", "roll"):
            assert np.array_equal(getattr(half, ch)[:, 0], 0.5 * getattr(full, ch)[:, 0])
            assert np.array_equal(getattr(half, ch)[:, 1:], getattr(full, ch)[:, 1:])


# --- the places that name seas agree with the registry ---------------------------------


def test_the_environments_reference_holds_the_registrys_table() -> None:
    text = (ROOT / "docs" / "environments.md").read_text(encoding="utf-8")
    assert seas_markdown() in text, (
        "docs/environments.md: the seas table differs from "
        "agents.cli.listing.seas_markdown():\n" + seas_markdown()
    )


def test_the_readme_names_the_seas_that_take_sea_state() -> None:
    text = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    found = re.search(r"`sea_state` needs ((?:`sea=)?\"\w+\"`?(?:,? (?:or )?`\"\w+\"`)*)", text)
    assert found, 'README.md: expected \'`sea_state` needs `sea="..."` or `"..."`\''
    assert tuple(re.findall(r"\"(\w+)\"", found.group(1))) == seas_taking("sea_state")


def test_the_docstrings_list_every_sea() -> None:
    from ship_landing_env.envs.landing import LandingEnv

    for doc in (LandingEnv.__doc__ or "", deck_model.__doc__ or ""):
        if doc:  # None under python -OO
            assert "{seas}" not in doc
            for name in SHIPPED:
                assert f'``"{name}"``' in doc, name
