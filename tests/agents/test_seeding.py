"""The episode seeds every evaluation and envelope resets with: pinned values (the
published results were flown with them), independence from the order of the
words, the bounds, and the cell seed's 1e-3 resolution."""

from __future__ import annotations

import numpy as np
import pytest

from agents.evaluation.grid import Cell
from agents.evaluation.seeding import cell_seed, envelope_episode_seed, episode_seed


@pytest.mark.parametrize(
    ("seed", "episode", "expected"),
    [
        (0, 0, 2968811710),
        (2026, 0, 2727543821),
        (2026, 1, 2351327623),
        (1, 2026, 3435286001),
        (2**40, 7, 2437431422),
    ],
)
def test_episode_seeds_are_the_published_ones(seed: int, episode: int, expected: int) -> None:
    got = episode_seed(seed, episode)
    assert got == expected and type(got) is int


def test_numpy_integers_give_the_same_plain_int() -> None:
    got = episode_seed(np.int64(2026), np.int32(1))
    assert got == 2351327623 and type(got) is int


@pytest.mark.parametrize(("seed", "episode"), [(-1, 0), (0, -1), (-5, -5)])
def test_negative_seeds_or_episodes_are_refused(seed: int, episode: int) -> None:
    with pytest.raises(ValueError, match=rf"^seed/episode: must be >= 0, got {seed}, {episode}$"):
        episode_seed(seed, episode)


def test_cell_seeds_are_the_published_ones_and_depend_on_every_coordinate() -> None:
    assert cell_seed(4099, Cell(0, 4)) == 2038878930
    assert cell_seed(4099, Cell(0, 4, 15.0, 30.0)) == 1109533093
    assert cell_seed(4099, Cell(0, 4, 0.0, 0.0)) == 2087229819  # calm wind is not "no wind"
    assert cell_seed(4099, Cell(9, 4, 15.0, 30.0)) == 1109533093  # not the grid index
    others = {
        cell_seed(4100, Cell(0, 4, 15.0, 30.0)),
        cell_seed(4099, Cell(0, 5, 15.0, 30.0)),
        cell_seed(4099, Cell(0, 4, 30.0, 15.0)),
        cell_seed(4099, Cell(0, 4, 15.0, 31.0)),
    }
    assert len(others) == 4 and 1109533093 not in others


def test_cell_seeds_resolve_speed_and_direction_to_1e_3() -> None:
    base = cell_seed(4099, Cell(0, 4, 15.0, 30.0))
    assert cell_seed(4099, Cell(0, 4, 15.0004, 30.0)) == base
    assert cell_seed(4099, Cell(0, 4, 15.0, 30.0004)) == base
    assert cell_seed(4099, Cell(0, 4, 15.001, 30.0)) == 765918310
    assert cell_seed(4099, Cell(0, 4, 15.0, 30.001)) != base


def test_cell_seed_accepts_0_and_refuses_negative_seeds() -> None:
    assert cell_seed(0, Cell(0, 4)) == cell_seed(0, Cell(3, 4))
    with pytest.raises(ValueError, match=r"^seed: must be >= 0, got -1$"):
        cell_seed(-1, Cell(0, 4))


def test_an_envelope_episode_seed_is_the_episode_seed_of_its_cell_seed() -> None:
    cell = Cell(3, 5, 30.0, 90.0)
    assert envelope_episode_seed(4099, cell, 2) == 3727540710
    assert envelope_episode_seed(4099, cell, 2) == episode_seed(cell_seed(4099, cell), 2)
    assert envelope_episode_seed(4099, cell, 3) != envelope_episode_seed(4099, cell, 2)


def test_a_cell_wind_without_a_direction_is_refused() -> None:
    with pytest.raises(
        ValueError, match=r"^cell: a wind needs a speed and a direction, got 15.0, None$"
    ):
        cell_seed(4099, Cell(0, 4, 15.0, None))
