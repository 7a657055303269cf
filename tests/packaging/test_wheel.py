"""A non-editable wheel carries the packages and every shipped asset."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ASSET_SUFFIXES = {".urdf", ".yaml", ".json", ".npz", ".zip", ".pkl", ".obj"}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(out),
            str(ROOT),
        ],
        check=True,
        cwd=out,
    )
    (whl,) = out.glob("ship_landing_env-*.whl")
    return whl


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
