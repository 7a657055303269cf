"""Ensembles of saved end-to-end agents (agents.policies.ensemble)."""

from __future__ import annotations

import json
import shutil
from importlib import resources
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401
from agents.evaluation.provenance import _policy_files
from agents.policies.ensemble import EnsemblePolicy
from agents.policies.registry import make_policy, resolve_policy_path
from agents.policies.sb3 import SB3Policy, policy_metadata

A, B = "e2e_bc_landing_v1", "e2e_bc_weighted_landing_v1"


def _manifest(tmp_path: Path, members: list[str], **extra: object) -> Path:
    path = tmp_path / "pair.ensemble.json"
    path.write_text(json.dumps({"members": members, "env_id": "ShipLanding/Landing-v1", **extra}))
    return path


def _fly(policies: list[object], steps: int = 40) -> list[np.ndarray]:
    """Each policy's commands on the same env states (the first policy flies)."""
    env = gym.make("ShipLanding/Landing-v1", episode_seconds=10.0)
    obs, _ = env.reset(seed=3)
    out: list[list[np.ndarray]] = [[] for _ in policies]
    start = np.array([True])
    for _ in range(steps):
        acts = [p.predict(obs[None], None, start)[0][0] for p in policies]  # type: ignore[attr-defined]
        for o, a in zip(out, acts):
            o.append(np.asarray(a))
        start = np.array([False])
        obs, _, term, trunc, _ = env.step(acts[0])
        if term or trunc:
            break
    env.close()
    return [np.stack(o) for o in out]


def test_the_median_of_three_follows_the_two_that_agree(tmp_path: Path) -> None:
    env = gym.make("ShipLanding/Landing-v1")
    ens = make_policy(str(_manifest(tmp_path, [A, B, B])), env)
    assert isinstance(ens, EnsemblePolicy) and len(ens.members) == 3
    a, b = make_policy(A, env), make_policy(B, env)
    got, ca, cb = _fly([ens, a, b])
    np.testing.assert_array_equal(got, cb)  # per component, median(a, b, b) = b
    assert not np.array_equal(ca, cb)  # the members do differ on these states


def test_the_mean_of_two_is_their_average(tmp_path: Path) -> None:
    env = gym.make("ShipLanding/Landing-v1")
    ens = make_policy(str(_manifest(tmp_path, [A, B], combine="mean")), env)
    got, ca, cb = _fly([ens, make_policy(A, env), make_policy(B, env)])
    np.testing.assert_allclose(got, (ca + cb) / 2, rtol=1e-6, atol=1e-7)


def test_members_resolve_relative_to_the_manifest_and_are_hashed(tmp_path: Path) -> None:
    root = Path(str(resources.files("assets.policies")))
    (tmp_path / "m").mkdir()
    for suffix in (".zip", ".json", "_vecnormalize.pkl"):
        shutil.copy(root / (A + suffix), tmp_path / "m" / (A + suffix))
    path = _manifest(tmp_path, [f"m/{A}.zip", B])
    assert resolve_policy_path(str(path)) == path
    assert policy_metadata(path)["env_id"] == "ShipLanding/Landing-v1"
    (tmp_path / "m" / "vecnormalize.pkl").write_bytes(b"a neighbour's statistics")
    files = {p.name for p in _policy_files([str(path)])}
    assert files == {
        path.name,
        f"{A}.zip",
        f"{A}_vecnormalize.pkl",
        f"{B}.zip",
        f"{B}_vecnormalize.pkl",
    }
    ens = make_policy(str(path), gym.make("ShipLanding/Landing-v1"))
    assert isinstance(ens, EnsemblePolicy)
    assert ens.members[0].path == tmp_path / "m" / f"{A}.zip"


@pytest.mark.parametrize(
    ("members", "extra", "match"),
    [
        ([A], {}, "members must be a list of two or more"),
        ("e2e", {}, "members must be a list"),
        ([A, B], {"combine": "vote"}, "combine must be one of median, mean"),
        ([A, "forecast"], {}, "must be a saved agent, not a scripted rule"),
        ([A, "ppo_landing"], {}, "not an end_to_end agent"),
    ],
)
def test_bad_manifests_are_refused_naming_the_field(
    tmp_path: Path, members: object, extra: dict[str, object], match: str
) -> None:
    path = tmp_path / "bad.ensemble.json"
    path.write_text(json.dumps({"members": members, **extra}))
    env = gym.make("ShipLanding/Landing-v1")
    with pytest.raises(ValueError, match=match):
        make_policy(str(path), env)


def test_members_must_share_a_decision_rate(tmp_path: Path) -> None:
    root = Path(str(resources.files("assets.policies")))
    for suffix in (".zip", "_vecnormalize.pkl"):
        shutil.copy(root / (A + suffix), tmp_path / ("fast" + suffix))
    meta = json.loads((root / (A + ".json")).read_text()) | {"decision_hz": 5.0}
    (tmp_path / "fast.json").write_text(json.dumps(meta))
    env = gym.make("ShipLanding/Landing-v1")
    assert isinstance(make_policy(str(tmp_path / "fast.zip"), env), SB3Policy)
    with pytest.raises(ValueError, match="share one decision rate"):
        make_policy(str(_manifest(tmp_path, ["fast.zip", B])), env)
    (tmp_path / "junk.ensemble.json").write_text("{not json")
    with pytest.raises(ValueError, match="cannot read the manifest"):
        make_policy(str(tmp_path / "junk.ensemble.json"), env)


def test_the_shipped_ensemble_loads_by_name_with_its_five_seeds() -> None:
    from agents.policies.registry import shipped_policy_names

    name = "e2e_bc_ensemble_landing_v1"
    assert name in shipped_policy_names()
    assert policy_metadata(resolve_policy_path(name))["env_id"] == "ShipLanding/Landing-v1"  # type: ignore[arg-type]
    env = gym.make("ShipLanding/Landing-v1")
    ens = make_policy(name, env)
    assert isinstance(ens, EnsemblePolicy) and ens.combine == "mean"
    names = [m.path.name for m in ens.members]
    assert names == ["e2e_bc_landing_v1.zip"] + [
        f"e2e_bc_landing_v1_seed{s}.zip" for s in range(1, 5)
    ]
    got, *each = _fly([ens, *(make_policy(n[:-4], env) for n in names)], steps=20)
    np.testing.assert_allclose(got, np.mean(each, axis=0), rtol=1e-6, atol=1e-7)


def test_the_envelope_command_flies_the_shipped_ensemble_by_name(tmp_path: Path) -> None:
    from agents.cli import main

    out = tmp_path / "envelope.json"
    argv = ["envelope", "--policy", "e2e_bc_ensemble_landing_v1", "--env", "ShipLanding/Landing-v1"]
    argv += ["--sea-states", "5", "--episodes", "2", "--seed", "1", "--workers", "1"]
    argv += ["--episode-seconds", "5", "--json", str(out), "--quiet"]
    assert main(argv) == 0
    data = json.loads(out.read_text())
    assert data["complete"] is True
    assert "e2e_bc_ensemble_landing_v1" in json.dumps(data)


def test_the_env_id_comes_from_the_members_and_must_agree(tmp_path: Path) -> None:
    path = tmp_path / "no_env.ensemble.json"
    path.write_text(json.dumps({"members": [A, B]}))
    assert policy_metadata(path)["env_id"] == "ShipLanding/Landing-v1"
    mixed = tmp_path / "mixed.ensemble.json"
    mixed.write_text(json.dumps({"members": [A, "e2e_bc_landing_irregular_v1"]}))
    with pytest.raises(ValueError, match="trained on different envs"):
        policy_metadata(mixed)
    wrong = tmp_path / "wrong.ensemble.json"
    wrong.write_text(json.dumps({"members": [A, B], "env_id": "ShipLanding/Landing-v0"}))
    with pytest.raises(ValueError, match="env_id is 'ShipLanding/Landing-v0'"):
        policy_metadata(wrong)
    with pytest.raises(ValueError, match="env_id is"):
        make_policy(str(wrong), gym.make("ShipLanding/Landing-v1"))
