"""The ``-v1`` ids stay exactly as published.

Every observation and reward of a few scripted episodes, bit for bit, on each
``-v1`` id (with and without wind), hashed. The digests were computed by this
module's ``_digest`` at commit 5ead268, before the ``-v2`` components were
added beside the ``-v1`` ones; any change to the v1 dynamics, sensing, wind,
random draws or observation layout changes them.

Like ``test_v0_frozen``, the last bits depend on the CPU's BLAS kernels (the
controller's allocation pseudo-inverse, the forecasters' matrix products): the
digests were pinned on an AVX2 machine (no AVX-512) with one BLAS thread.
``scripts/test.sh`` pins the arithmetic to that level on any x86-64 CPU with AVX2
(numpy's SIMD loops at X86_V3 by ``NPY_DISABLE_CPU_FEATURES``, OpenBLAS's Haswell
kernels by ``OPENBLAS_CORETYPE``): on an AVX-512 CPU without those settings every
case differs in its last bits. A digest that does not match under ``scripts/test.sh``
is a change of behaviour: re-pin only by running 5ead268's code on that machine."""

from __future__ import annotations

from typing import Any

import pytest

CASES: list[tuple[str, dict[str, Any], str]] = [
    ("ShipLanding/Timing-v1", {}, "21f9ea68152be042"),
    ("ShipLanding/Landing-v1", {}, "557733486901c656"),
    ("ShipLanding/TimingIrregular-v1", {}, "67b4dbd1d3a98c96"),
    ("ShipLanding/LandingIrregular-v1", {}, "5de7b9f560d77d7d"),
    ("ShipLanding/TimingIrregular-v1", {"forecaster": "oracle"}, "e91e898e0b51ae00"),
]


@pytest.mark.parametrize(("env_id", "kwargs", "digest"), CASES)
def test_v1_episodes_are_bit_identical(
    env_id: str, kwargs: dict[str, Any], digest: str, episode_digest: Any
) -> None:
    assert episode_digest(env_id, kwargs) == digest
