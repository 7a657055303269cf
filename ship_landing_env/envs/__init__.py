"""Gymnasium environments: ``ShipLanding/Landing-v0`` and ``ShipLanding/Timing-v0``."""

from __future__ import annotations

from ship_landing_env.envs.config import DEFAULT_FORECASTER
from ship_landing_env.envs.criteria import LandingCriteria
from ship_landing_env.envs.judge import OUTCOMES
from ship_landing_env.envs.landing import LandingEnv
from ship_landing_env.envs.timing import TimingEnv

__all__ = ["DEFAULT_FORECASTER", "OUTCOMES", "LandingCriteria", "LandingEnv", "TimingEnv"]
