from __future__ import annotations

import pytest

import ship_landing_env

ENV_IDS = ship_landing_env.ENV_IDS


@pytest.fixture(params=ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    return request.param
