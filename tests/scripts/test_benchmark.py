"""scripts/benchmark.py and scripts/studies/landing_gif.py run with tiny budgets."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from scripts import benchmark as bench
from scripts import reference_benchmark as ref
from scripts._benchmark_profile import ENGINE_CALLS, owner_of
from scripts.studies import landing_gif as gif
from ship_landing_env.sim.quiet import silenced_fds

with silenced_fds():
    import pybullet as pb

ROOT = Path(__file__).resolve().parents[2]
STEP_SIMULATION = pb.stepSimulation


@pytest.mark.slow
def test_benchmark_writes_json_and_markdown(tmp_path: Path) -> None:
    args = bench.Args(
        steps=500,
        resets=5,
        vec_steps=20,
        vec_envs=(1,),
        compare_ids=("ShipLanding/Landing-v0", "ShipLanding/NoSuchId-v9"),
        rounds=2,
        compare_steps=30,
        compare_resets=1,
        profile_parts=("ShipLanding/Landing-v0",),
        profile_steps=30,
        batch_envs=(1, 2),
        batch_steps=2,
        out_json=tmp_path / "b.json",
        out_md=tmp_path / "b.md",
    )
    res = bench.main(args)
    assert res["steps_per_s"]["median"] > 0 and res["reset_ms"] > 0
    saved = json.loads((tmp_path / "b.json").read_text())
    assert saved["env_id"] == "ShipLanding/Landing-v0"
    assert set(saved["provenance"]) >= {"commit", "uncommitted_changes", "weights_sha256"}
    comp = saved["comparison"]
    assert list(comp["ours"]) == ["ShipLanding/Landing-v0"] and comp["ratios"] == {}
    assert comp["skipped"] == {"ShipLanding/NoSuchId-v9": "not registered"}
    assert len(comp["ours"]["ShipLanding/Landing-v0"]["steps_per_s"]["rounds"]) == 2
    assert saved["reference"] is None and saved["reference_gpd"] is None
    assert saved["profile_parts"]["ShipLanding/Landing-v0"]["steps"] == 30
    md = (tmp_path / "b.md").read_text()
    assert "| Reset |" in md
    assert "Not timed: `ShipLanding/NoSuchId-v9` (not registered)" in md
    assert "| physics substep loop (`World.step`, less its PyBullet calls) |" in md
    assert "| physics engine (the step's PyBullet calls, wherever made) |" in md
    assert "zero actions, 2 interleaved rounds" in md
    inproc = saved["in_process"]
    assert inproc["env_id"] == bench.TARGET_ID and set(inproc["sync"]) == {"1", "2"}
    assert all(v > 0 for v in [*inproc["sync"].values(), *inproc["loop"].values()])
    assert f"| `{bench.TARGET_ID}`, 2 separate envs in one process" in md
    assert f"Command: `{bench.HEADLINE_COMMAND}`" in md  # not run from the command line
    other = bench.markdown({**res, "command": "python -m scripts.benchmark --steps 500"})
    assert other.rstrip().endswith("Command: `python -m scripts.benchmark --steps 500`.")
    assert "forecast_spread" not in md


def test_benchmark_times_the_spread_path(tmp_path: Path) -> None:
    """With ``forecast_spread`` the timed envs carry the spread and the forecaster's
    cost is that of ``predict_distribution`` (the call the env makes)."""
    env = bench.make("ShipLanding/Timing-v1", "lstm_sea", forecast_spread=True)
    env.reset(seed=0)
    assert bench.base(env).layout.spread
    with_spread = bench.forecaster_cost_us(env, calls=50)["per_call_us"]
    env.close()
    assert with_spread > 0
    args = bench.Args(
        env_id="ShipLanding/Timing-v1", forecaster="lstm_sea", forecast_spread=True, steps=200,
        resets=2, vec_steps=10, vec_envs=(1,), extra_env_ids=(), compare_ids=(), profile_parts=(),
        batch_envs=(), out_json=tmp_path / "s.json", out_md=tmp_path / "s.md",
    )  # fmt: skip
    res = bench.main(args)
    assert res["forecast_spread"] is True and res["comparison"] is None
    assert res["in_process"] is None
    assert "forecaster `lstm_sea` with forecast_spread=True" in (tmp_path / "s.md").read_text()


def test_landing_gif(tmp_path: Path) -> None:
    out = gif.main(gif.Args(seed=3, fps=5, lead_s=0.5, width=160, out=tmp_path / "l.gif"))
    assert (tmp_path / "l.gif").stat().st_size > 1000
    assert out["outcome"] in ("success", "outside_rest_period")


def _stand_in_peers(root: Path) -> None:
    """Stand-ins for PyFlyt and gym-pybullet-drones under ``root``: CartPole under
    the peers' ids, taking their rate keywords; the HoverAviary stand-in refuses to
    be built unless its process has one OpenMP thread."""
    fake = root / "PyFlyt"
    (fake / "gym_envs").mkdir(parents=True)
    (fake / "__init__.py").write_text('__version__ = "0.0-test"\n')
    (fake / "gym_envs" / "__init__.py").write_text(
        "import gymnasium as gym\n"
        "from gymnasium.envs.classic_control import CartPoleEnv\n"
        "class Quad(CartPoleEnv):\n"
        "    def __init__(self, agent_hz=40):\n"
        "        super().__init__()\n"
        "        self.env_step_ratio = 120 // agent_hz\n"
        'gym.register("PyFlyt/QuadX-Hover-v4", Quad)\n'
    )
    gpd = root / "gym_pybullet_drones"
    gpd.mkdir()
    (gpd / "__init__.py").write_text(
        "import os\n"
        "import gymnasium as gym\n"
        "from gymnasium.envs.classic_control import CartPoleEnv\n"
        '__version__ = "0.1-test"\n'
        "class Hover(CartPoleEnv):\n"
        "    def __init__(self, pyb_freq=240, ctrl_freq=240):\n"
        '        assert os.environ["OMP_NUM_THREADS"] == "1"\n'
        "        super().__init__()\n"
        "        self.PYB_FREQ, self.CTRL_FREQ = pyb_freq, ctrl_freq\n"
        'print("[INFO] a peer printing to stdout")\n'
        'gym.register("hover-aviary-v0", Hover)\n'
    )


def test_comparison_interleaves_our_ids_and_the_peers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``compare`` runs one worker per env (``python -m scripts.reference_benchmark
    --serve``), times every env once per round and divides our medians by the peers'."""
    _stand_in_peers(tmp_path)
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    monkeypatch.setenv("OMP_NUM_THREADS", "2")  # the workers get 1 whatever the parent has
    args = bench.Args(
        compare_ids=("ShipLanding/Landing-v0",), reference_python=sys.executable,
        gpd_python=sys.executable, rounds=3, compare_steps=40, compare_resets=2,
    )  # fmt: skip
    comp, peers = bench.compare(args)
    assert comp is not None and comp["skipped"] == {}
    py, gpd = peers["pyflyt"], peers["gpd"]
    assert py["package"] == "PyFlyt 0.0-test" and py["env_id"] == "PyFlyt/QuadX-Hover-v4"
    assert gpd["package"] == "gym-pybullet-drones 0.1-test" and gpd["env_id"] == "hover-aviary-v0"
    assert py["control_hz"] == 30 and gpd["control_hz"] == 30 and gpd["physics_hz"] == 240
    # CartPole pushed left every step falls within ~10 steps: episodes end and reset
    assert py["episode_ends"] >= 3 * 40 // 20
    ours = comp["ours"]["ShipLanding/Landing-v0"]
    assert ours["episode_ends"] == 0 and ours["control_hz"] == 30  # hovering, 300-s episodes
    for f in (py, gpd, ours):
        r = f["steps_per_s"]
        assert len(r["rounds"]) == 3 and r["min"] <= r["median"] <= r["max"] == r["best"]
        assert r["median"] == pytest.approx(float(np.median(r["rounds"])))
        assert f["reset_ms"] > 0
    ratio = comp["ratios"]["ShipLanding/Landing-v0"]
    assert ratio["pyflyt"] == ours["steps_per_s"]["median"] / py["steps_per_s"]["median"]
    assert ratio["gpd"] == ours["steps_per_s"]["median"] / gpd["steps_per_s"]["median"]
    res = {"comparison": comp, "reference": py, "reference_gpd": gpd}
    rows = {a: (b, c) for a, b, c in bench.comparison_rows(res)}
    over = rows["`ShipLanding/Landing-v0` over PyFlyt / gym-pybullet-drones (medians)"]
    assert over == (f"{ratio['pyflyt']:.1f}× / {ratio['gpd']:.1f}×", "")
    assert "episode ends in its timed steps" in " ".join(bench.comparison_notes(res))


def test_worker_that_cannot_build_its_env_is_reported() -> None:
    with pytest.raises(bench.WorkerError, match="NoSuchEnv"):
        bench.Worker(sys.executable, "ours", "ShipLanding/NoSuchEnv-v0", 30, 0)
    with pytest.raises(ValueError, match="compare_steps"):
        bench.compare(bench.Args(compare_steps=0))


def test_round_order_rotates() -> None:
    keys = ["a", "b", "c"]
    assert [bench.round_order(keys, r) for r in range(4)] == [
        ["a", "b", "c"], ["b", "c", "a"], ["c", "a", "b"], ["a", "b", "c"]
    ]  # fmt: skip
    assert bench.round_order([], 2) == []


class _Nested:
    def inner(self, x: int) -> int:
        time.sleep(0.05)
        return x + 1

    def outer(self, x: int) -> int:
        time.sleep(0.01)
        return 2 * self.inner(x)


def test_part_timer_counts_nested_time_once() -> None:
    obj = _Nested()
    timer = bench.PartTimer()
    assert timer.wrap(obj, "inner", "in") and timer.wrap(obj, "outer", "out")
    assert not timer.wrap(obj, "missing", "x") and "x" not in timer.seconds
    assert obj.outer(3) == 8  # the wrapped calls return what the methods return
    assert timer.calls == {"in": 1, "out": 1}
    assert timer.seconds["in"] >= 0.05 and 0.01 <= timer.seconds["out"] < 0.045
    timer.on = False
    obj.outer(0)
    assert timer.calls == {"in": 1, "out": 1}


def test_profile_parts_of_a_step() -> None:
    prof = bench.profile_parts("ShipLanding/Landing-v0", 60, 0)
    parts = prof["parts_us"]
    assert set(parts) <= {*bench.PART_LABELS} and "estimation" not in parts  # v0: no filters
    assert all(v > 0 for k, v in parts.items() if k != "wind")  # v0 flies in still air
    assert sum(parts.values()) == pytest.approx(prof["step_us"])
    calls = prof["calls_per_step"]
    assert calls["physics"] == calls["controller"] == calls["observation"] == 1.0
    assert calls["wind"] == 0.0
    # 8 substeps of force, torque and stepSimulation, plus the UAV's pose and velocity
    assert calls["engine"] >= 26.0
    # v0: a forecast per 0.5 s sample at 30 Hz control, one in 15 steps
    assert calls["forecaster"] == pytest.approx(1 / 15, abs=0.02)
    assert prof["step_us_unwrapped"] > 0
    assert pb.stepSimulation is STEP_SIMULATION  # PyBullet's own functions are back


def test_profile_parts_of_a_v2_step() -> None:
    """The v2 parts: the navigation and pad filters, and the wind with its anemometer."""
    prof = bench.profile_parts("ShipLanding/LandingIrregular-v2", 40, 0)
    parts, calls = prof["parts_us"], prof["calls_per_step"]
    assert set(parts) == {*bench.PART_LABELS}
    assert all(v > 0 for v in parts.values())
    assert calls["wind"] == 3.0  # the air at the UAV, the anemometer for control and obs
    assert calls["estimation"] >= 4.0  # propagate, update, estimate; the pad filter's


def test_wrapped_env_steps_as_before() -> None:
    """Wrapping the parts changes no number the env computes."""
    envs = [gym.make("ShipLanding/LandingIrregular-v2") for _ in range(2)]
    timer = bench.PartTimer()
    u = envs[1].unwrapped
    for _, owner, name in bench.PARTS:
        target = owner_of(u, owner)
        if target is not None:
            assert timer.wrap(target, name, name)
    try:
        for name in ENGINE_CALLS:
            assert timer.wrap(pb, name, "engine")
        obs = [e.reset(seed=5)[0] for e in envs]
        action = np.array([0.3, -0.2, -0.5, 0.1], dtype=np.float32)
        for _ in range(40):
            obs = [e.step(action)[0] for e in envs]
    finally:
        timer.restore()
    np.testing.assert_array_equal(obs[0], obs[1])
    assert timer.calls["step"] == timer.calls["propagate"] == 40
    assert timer.calls["engine"] >= 2 * 40 * 26  # both envs' PyBullet calls


def test_reference_benchmark_times_one_env_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without ``--serve`` the script times one env and prints one JSON line."""
    _stand_in_peers(tmp_path)
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    for actions in ("random", "zero"):
        cmd = [sys.executable, "-m", "scripts.reference_benchmark", "--suite", "pyflyt"]
        cmd += ["--steps", "200", "--block", "100", "--resets", "2", "--actions", actions]
        out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
        res = json.loads(out.splitlines()[-1])
        assert res["package"] == "PyFlyt 0.0-test" and res["control_hz"] == 30
        assert res["steps_per_s"]["best"] >= res["steps_per_s"]["median"] > 0
    with pytest.raises(ValueError, match="suite"):
        ref.make_env("bullet", "", 30)
