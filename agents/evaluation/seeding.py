"""The reset seeds of evaluation episodes: policy-independent, so every policy in a
run meets the same seas, episode by episode.

Episode ``i`` of an evaluation seeded ``S`` resets with :func:`episode_seed`
``(S, i)``; episode ``i`` of an envelope cell with :func:`envelope_episode_seed`
``(S, cell, i)``, from the cell's coordinates (not its place in the grid). Both
draw one 32-bit word from a :class:`numpy.random.SeedSequence` of the integers
named, NumPy's recommended way to derive independent streams from a root seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from agents.evaluation.grid import Cell

__all__ = ["cell_seed", "envelope_episode_seed", "episode_seed"]


def episode_seed(seed: int, episode: int) -> int:
    """Seed of episode ``episode`` in an evaluation seeded ``seed`` (policy-independent)."""
    if seed < 0 or episode < 0:
        raise ValueError(f"seed/episode: must be >= 0, got {seed}, {episode}")
    return int(np.random.SeedSequence([int(seed), int(episode)]).generate_state(1)[0])


def cell_seed(seed: int, cell: Cell) -> int:
    """The seed of a cell's episodes: from the envelope's seed and the cell's
    coordinates (speed and direction to 1e-3), not from the policy or the grid."""
    if seed < 0:
        raise ValueError(f"seed: must be >= 0, got {seed}")
    words = [int(seed), int(cell.sea_state), 0, 0, 0]
    if cell.has_wind:
        speed, direction = cell.wind_speed_kn, cell.wind_direction_deg
        if speed is None or direction is None:
            raise ValueError(
                f"cell: a wind needs a speed and a direction, got {speed}, {direction}"
            )
        words[2:] = [1, round(speed * 1000), round(direction * 1000)]
    return int(np.random.SeedSequence(words).generate_state(1)[0])


def envelope_episode_seed(seed: int, cell: Cell, episode: int) -> int:
    """The reset seed of episode ``episode`` of ``cell`` (policy-independent)."""
    return episode_seed(cell_seed(seed, cell), episode)
