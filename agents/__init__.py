"""Landing policies, SB3 helpers and the ``ship-landing`` command line."""

from __future__ import annotations
