"""The ``-v2`` ids stay as frozen when their reporting seed was flown.

The same episodes and hash as ``test_v1_frozen`` (every observation and reward of
a few scripted episodes), computed at the commit that froze the ``-v2`` ids, before
their reporting run. Any change to a v2 component, its random draws or its
observation layout changes them: such a change is a new id (``-v3``). Pinned, like
``test_v1_frozen``'s, with AVX2 arithmetic and one BLAS thread, which ``scripts/test.sh``
sets on any x86-64 CPU with AVX2."""

from __future__ import annotations

from typing import Any

import pytest

CASES: list[tuple[str, dict[str, Any], str]] = [
    ("ShipLanding/Timing-v2", {}, "4d5c49cc94c8146e"),
    ("ShipLanding/Landing-v2", {}, "68c0a298ca4e08fd"),
    ("ShipLanding/TimingIrregular-v2", {}, "ca7cff73ebd6ba81"),
    ("ShipLanding/LandingIrregular-v2", {}, "d19f2256f0894f3d"),
    ("ShipLanding/TimingIrregular-v2", {"forecaster": "oracle"}, "99c2b8f8aa41d002"),
]


@pytest.mark.parametrize(("env_id", "kwargs", "digest"), CASES)
def test_v2_episodes_are_bit_identical(
    env_id: str, kwargs: dict[str, Any], digest: str, episode_digest: Any
) -> None:
    assert episode_digest(env_id, kwargs) == digest
