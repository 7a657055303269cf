"""scripts/studies/train_speed.py: the policy digest is the parameters' and the timed
run trains a real agent."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import pytest
import torch

from scripts.studies import train_speed


def _zip(path: Path, state: dict[str, torch.Tensor]) -> Path:
    buf = io.BytesIO()
    torch.save(state, buf)
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("policy.pth", buf.getvalue())
    return path


def test_the_digest_follows_the_parameters_not_their_order(tmp_path: Path) -> None:
    a = {"w": torch.arange(6.0).reshape(2, 3), "b": torch.zeros(3)}
    b = {"b": torch.zeros(3), "w": torch.arange(6.0).reshape(2, 3)}
    c = {"w": torch.arange(6.0).reshape(2, 3), "b": torch.tensor([0.0, 0.0, 1e-30])}
    da = train_speed.policy_digest(_zip(tmp_path / "a.zip", a))
    assert da == train_speed.policy_digest(_zip(tmp_path / "b.zip", b))
    assert da != train_speed.policy_digest(_zip(tmp_path / "c.zip", c))


def test_a_bad_budget_is_named() -> None:
    with pytest.raises(ValueError, match="timesteps"):
        train_speed.main(train_speed.Args(timesteps=0))


def test_two_runs_of_the_recipe_learn_the_same_agent(tmp_path: Path) -> None:
    runs = [
        train_speed.main(
            train_speed.Args(timesteps=32, n_steps=32, json_out=tmp_path / f"{k}.json")
        )
        for k in range(2)
    ]
    assert runs[0]["policy_sha256"] == runs[1]["policy_sha256"]
    assert runs[0]["decisions_per_s"] > 0 and (tmp_path / "0.json").exists()
    assert "--wrapper vertical" in runs[0]["recipe"]
    split = runs[0]["split_s"]
    assert set(split) == {"env_steps", "wrapper", "policy_forward", "ppo_update", "rest"}
    assert split["env_steps"] > 0 and split["policy_forward"] > 0 and split["ppo_update"] > 0
    assert sum(split.values()) == pytest.approx(runs[0]["wall_s"], abs=0.05)


def test_the_timers_are_taken_off_again() -> None:
    from ship_landing_env.envs.base import ShipLandingBase

    before = ShipLandingBase.__dict__["step"]
    with train_speed._split_timers() as seconds:
        assert ShipLandingBase.__dict__["step"] is not before
    assert ShipLandingBase.__dict__["step"] is before and seconds == {}
