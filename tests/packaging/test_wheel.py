"""A non-editable wheel carries the packages and every shipped asset, builds
without setuptools warnings, and installs as a light core: with dependency
resolution into a fresh venv it runs the environments and pulls no torch,
stable-baselines3, matplotlib or tqdm."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from dataclasses import dataclass
from pathlib import Path

import pytest

import ship_landing_env

ROOT = Path(__file__).resolve().parents[2]
ASSET_SUFFIXES = {".urdf", ".yaml", ".json", ".npz", ".zip", ".pkl", ".obj"}
CORE_REQUIREMENTS = {"gymnasium", "numpy", "pybullet", "pyyaml"}
NOT_IN_CORE = ("torch", "stable_baselines3", "matplotlib", "tqdm")
BANNER = ("pybullet build time", "argv[0]")


@dataclass(frozen=True)
class Built:
    wheel: Path
    log: str
    """pip's verbose output of the build (setuptools' warnings land here)."""


def _clean_env() -> dict[str, str]:
    """This environment without the dev venv or the checkout on the path."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Built:
    # Build from a copy of the sources: no build/ or egg-info in the checkout, no
    # stale files from an earlier build, and no race between xdist workers.
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for pkg in ("ship_landing_env", "predictors", "agents", "assets"):
        shutil.copytree(ROOT / pkg, src / pkg, ignore=ignore)
    out = tmp_path_factory.mktemp("wheel")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-v",
            "-w",
            str(out),
            str(src),
        ],
        cwd=out,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    (whl,) = out.glob("ship_landing_env-*.whl")
    return Built(whl, res.stdout + res.stderr)


@pytest.fixture(scope="module")
def wheel(built: Built) -> Path:
    return built.wheel


@pytest.mark.slow
def test_wheel_holds_all_assets(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = [
        p.relative_to(ROOT).as_posix()
        for p in (ROOT / "assets").rglob("*")
        if p.suffix in ASSET_SUFFIXES
    ]
    missing = [s for s in shipped if s not in names]
    assert not missing, f"assets missing from the wheel: {missing}"
    for pkg in ("ship_landing_env", "predictors", "agents", "assets"):
        assert f"{pkg}/__init__.py" in names
        assert f"{pkg}/py.typed" in names or pkg == "assets"


@pytest.mark.slow
def test_wheel_install_imports_outside_the_checkout(wheel: Path, tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    # Install the wheel by unpacking it (what pip does for a pure wheel), and let the
    # new venv see this venv's third-party packages (numpy, pybullet, ...) but not
    # the editable checkout: a .pth line adds a directory without running its .pth files.
    zipfile.ZipFile(wheel).extractall(site)
    Path(site, "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    code = (
        "import assets, ship_landing_env, predictors, agents, pathlib, sys\n"
        f"root = pathlib.Path({str(ROOT)!r})\n"
        "for m in (assets, ship_landing_env, predictors, agents):\n"
        "    assert root not in pathlib.Path(m.__file__).resolve().parents, m.__file__\n"
        "from ship_landing_env.deck import deck_model\n"
        "assert deck_model('knox').motion(1.0).shape == (3,)\n"
        "import gymnasium as gym\n"
        "env = gym.make('ship_landing_env:ShipLanding/Timing-v0')\n"
        "obs, _ = env.reset(seed=0)\n"
        "from agents.policies import make_policy\n"
        "for name in ('forecast', 'ppo_timing'):\n"
        "    action, _ = make_policy(name, env).predict(obs)\n"
        "    env.step(action)\n"
        "from predictors import load_forecaster\n"
        "assert load_forecaster('lstm').predict([[0.0, 0.0, 0.0]] * 40).shape == (20, 3)\n"
        "files = [p for p in assets.ASSETS_DIR.rglob('*') if p.is_file()]\n"
        "print(len(files))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    res = subprocess.run(
        [str(py), "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr


@pytest.mark.slow
def test_wheel_builds_without_setuptools_warnings(built: Built) -> None:
    warnings = [
        line.strip()
        for line in built.log.splitlines()
        if re.search(r"Deprecat|BuildBackendWarning|SetuptoolsWarning", line)
    ]
    assert not warnings, "\n".join(warnings)


@pytest.mark.slow
def test_wheel_metadata_is_single_sourced_and_light(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as z:
        (meta_name,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
        meta = z.read(meta_name).decode()
        entry_points = next(
            z.read(n).decode() for n in z.namelist() if n.endswith("entry_points.txt")
        )
    assert f"\nVersion: {ship_landing_env.__version__}\n" in meta
    assert "\nLicense-Expression: MIT\n" in meta
    assert "License :: " not in meta
    core = {
        re.split(r"[<>=!~\[ ;]", line.split(": ", 1)[1])[0].lower()
        for line in meta.splitlines()
        if line.startswith("Requires-Dist: ") and "extra ==" not in line
    }
    assert core == CORE_REQUIREMENTS
    extras = {line.split(": ", 1)[1] for line in meta.splitlines() if "Provides-Extra" in line}
    assert extras == {"agents", "train", "seakeeping", "ray", "rllib", "dev"}
    assert 'Requires-Dist: ship-landing-env[agents,ray,rllib,train]; extra == "dev"' in meta
    assert re.search(r'Requires-Dist: torch<2\.15,>=[0-9.]+; extra == "train"', meta)
    assert re.search(r'Requires-Dist: stable-baselines3[^;]*; extra == "agents"', meta)
    assert "ship-landing = agents._entry:main" in entry_points


@pytest.mark.slow
def test_core_install_with_dependency_resolution(wheel: Path, tmp_path: Path) -> None:
    """``pip install <wheel>`` into a fresh venv (dependencies from the index):
    the envs run, pybullet's banner stays off the terminal, the heavy extras are
    absent and the ``ship-landing`` command names the extra it needs."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    env = {**_clean_env(), "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    # This venv's pip, installing into the new one (``--python``): a plain install
    # that resolves the dependencies, without seeding pip into the fresh venv.
    res = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(py), "install", str(wheel)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    code = (
        "import importlib.util, pathlib\n"
        "import gymnasium as gym\n"
        "for env_id in ('ShipLanding/Landing-v0', 'ShipLanding/Timing-v0'):\n"
        "    env = gym.make('ship_landing_env:' + env_id)\n"
        "    obs, _ = env.reset(seed=0)\n"
        "    obs, *_ = env.step(env.action_space.sample())\n"
        "    assert env.observation_space.contains(obs)\n"
        "    env.close()\n"
        "import ship_landing_env\n"
        f"root = pathlib.Path({str(ROOT)!r})\n"
        "assert root not in pathlib.Path(ship_landing_env.__file__).resolve().parents\n"
        "print(ship_landing_env.__version__)\n"
        f"for name in {NOT_IN_CORE!r}:\n"
        "    assert importlib.util.find_spec(name) is None, name\n"
        "    try:\n"
        "        __import__(name)\n"
        "    except ImportError:\n"
        "        pass\n"
        "    else:\n"
        "        raise AssertionError(name + ' imports in the core install')\n"
    )
    run = subprocess.run(
        [str(py), "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout == f"{ship_landing_env.__version__}\n"
    assert not [b for b in BANNER if b in run.stdout + run.stderr], run.stdout + run.stderr
    cli = subprocess.run(
        [str(venv / "bin" / "ship-landing"), "demo"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert cli.returncode == 1
    assert "pip install 'ship-landing-env[agents]'" in cli.stderr
    assert "Traceback" not in cli.stderr
