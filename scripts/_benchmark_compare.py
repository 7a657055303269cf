"""The side-by-side comparison of ``scripts/benchmark.py``: each env (ours and the
peers') in its own interpreter (``python -m scripts.reference_benchmark --serve``, one
BLAS thread), timed in interleaved rounds so the load of a shared machine falls on
every env alike; and the speed targets the comparison is read against.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from scripts.reference_benchmark import PREFIX

__all__ = [
    "BLAS_ENV",
    "PEER_NAMES",
    "TARGET_ID",
    "TARGET_BATCH_RATIO",
    "TARGET_ENGINE_SHARE",
    "TARGET_RATIOS",
    "TARGET_RESET_MS",
    "Worker",
    "WorkerError",
    "compare_entries",
    "round_order",
    "round_spread",
]

ROOT = Path(__file__).resolve().parents[1]


BLAS_ENV: dict[str, str] = {
    k: "1"
    for k in (
        "OMP_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "MKL_NUM_THREADS",
        "NUMEXPR_NUM_THREADS",
        "VECLIB_MAXIMUM_THREADS",
    )
}
"""One BLAS / OpenMP thread in every worker process of the comparison."""

TARGET_ID = "ShipLanding/LandingIrregular-v2"
"""The id the speed targets are set for (every part on)."""
TARGET_RATIOS: dict[str, float] = {"pyflyt": 10.0, "gpd": 3.0}
"""Step rate targets of ``TARGET_ID`` over each peer's (medians): the speed issue's
10× and 3× (an earlier round asked 5× and 1.5×)."""
TARGET_ENGINE_SHARE = 0.30
"""The physics engine's target share of ``TARGET_ID``'s step (the per-part table)."""
TARGET_BATCH_RATIO = 2.0
"""A vectorised batch of 32 envs against 32 separate envs in one process."""
TARGET_RESET_MS = 5.0
"""Reset time target of our ids."""
PEER_NAMES: dict[str, str] = {"pyflyt": "PyFlyt", "gpd": "gym-pybullet-drones"}


class WorkerError(RuntimeError):
    """A comparison worker that could not build its env or stopped answering."""


class Worker:
    """One env in its own interpreter (``python -m scripts.reference_benchmark
    --serve``, one BLAS thread), timed on request; ``info`` describes its env."""

    def __init__(self, python: str, suite: str, env_id: str, control_hz: int, seed: int) -> None:
        cmd = [python, "-m", "scripts.reference_benchmark", "--serve", "--suite", suite]
        cmd += ["--control-hz", str(control_hz), "--seed", str(seed)]
        if env_id:
            cmd += ["--env-id", env_id]
        self.label = env_id or suite
        self._stderr = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(
            cmd, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            text=True, env={**os.environ, **BLAS_ENV},
        )  # fmt: skip
        self.info = self._read()

    def _read(self) -> dict[str, Any]:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:  # skip what the simulators print themselves
            if PREFIX in line:
                out: dict[str, Any] = json.loads(line.split(PREFIX, 1)[1])
                if "error" in out:
                    self.close()
                    raise WorkerError(f"{self.label}: {out['error']}")
                return out
        self.proc.wait(timeout=60)
        self._stderr.seek(0)
        tail = self._stderr.read()[-1500:].strip()
        self.close()
        raise WorkerError(
            f"{self.label}: the worker exited with code {self.proc.returncode}: {tail}"
        )

    def ask(self, op: str, n: int) -> dict[str, Any]:
        """Time ``n`` steps (``op="steps"``) or resets (``op="resets"``)."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps({"op": op, "n": n}) + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        """Close the worker's stdin (it then exits) and wait for it."""
        if self.proc.poll() is None:
            try:
                self.proc.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.communicate()
        elif self.proc.stdin is not None and not self.proc.stdin.closed:
            self.proc.stdin.close()
        if self.proc.stdout is not None and not self.proc.stdout.closed:
            self.proc.stdout.close()
        self._stderr.close()


def round_spread(values: list[float]) -> dict[str, Any]:
    """Median, min and max of per-round values (``best`` = max, as the headline's)."""
    return {
        "median": float(np.median(values)),
        "best": float(np.max(values)),
        "min": float(np.min(values)),
        "max": float(np.max(values)),
        "rounds": [float(v) for v in values],
    }


def round_order(keys: list[str], r: int) -> list[str]:
    """The order of round ``r``: ``keys`` rotated left by ``r``, so each env leads
    once every ``len(keys)`` rounds (a slow start of the machine's other load
    falls on each in turn)."""
    if not keys:
        return []
    k = r % len(keys)
    return keys[k:] + keys[:k]


def compare_entries(
    entries: list[tuple[str, str, str, str]],
    skipped: dict[str, str],
    rounds: int,
    steps: int,
    resets: int,
    hz: int,
    seed: int,
) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Time every entry ``(key, python, suite, env id)`` in its own :class:`Worker`:
    ``rounds`` interleaved rounds (the order rotated by one per round) of ``steps``
    zero-action steps and ``resets`` resets, peers at ``hz`` control (0: their
    default). A worker that cannot be built joins ``skipped``. Returns
    ``(comparison, peers)`` as :func:`scripts.benchmark.compare` does."""
    workers: dict[str, Worker] = {}
    rates: dict[str, list[float]] = {}
    resets_ms: dict[str, list[float]] = {}
    ends: dict[str, int] = {}
    try:
        for key, python, suite, env_id in entries:
            try:
                workers[key] = Worker(python, suite, env_id, hz, seed)
            except WorkerError as exc:
                skipped[key] = str(exc)
        for k in skipped:
            print(f"comparison: skipping {k}: {skipped[k]}", file=sys.stderr)
        keys = list(workers)
        for k in keys:
            rates[k], resets_ms[k], ends[k] = [], [], 0
        for r in range(rounds):
            for k in round_order(keys, r):
                out = workers[k].ask("steps", steps)
                rates[k].append(out["steps_per_s"])
                ends[k] += int(out["episode_ends"])
                resets_ms[k].append(workers[k].ask("resets", resets)["reset_ms"])
                print(
                    f"comparison round {r + 1}/{rounds}: {k}: {rates[k][-1]:,.0f} steps/s, "
                    f"reset {resets_ms[k][-1]:.2f} ms",
                    file=sys.stderr,
                )
    finally:
        for w in workers.values():
            w.close()
    figures = {
        k: {
            **workers[k].info,
            "steps_per_s": round_spread(rates[k]),
            "reset_ms": float(np.median(resets_ms[k])),
            "episode_ends": ends[k],
        }
        for k in workers
    }
    peers = {k: figures.pop(k) for k in PEER_NAMES if k in figures}
    ratios = {
        env_id: {p: f["steps_per_s"]["median"] / peers[p]["steps_per_s"]["median"] for p in peers}
        for env_id, f in figures.items()
        if peers
    }
    comparison = {
        "actions": "zero",
        "rounds": rounds,
        "steps_per_round": steps,
        "resets_per_round": resets,
        "blas_threads": 1,
        "peer_control_hz": hz,
        "ours": figures,
        "ratios": ratios,
        "targets": {"env_id": TARGET_ID, "ratios": TARGET_RATIOS, "reset_ms": TARGET_RESET_MS},
        "skipped": skipped,
    }
    return comparison, peers
