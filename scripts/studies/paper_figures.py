"""Figures of the paper reproduction (Figs. 2-7 of Yu et al.), written as PNGs.

A module of ``scripts.studies.reproduce_paper`` (``python -m scripts.studies.reproduce_paper``
writes them), with no command line of its own."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from agents.figures import save_png

CHANNELS = ("heave (m)", "pitch (deg)", "roll (deg)")
_TO_REPORT = np.array([1.0, 180.0 / math.pi, 180.0 / math.pi])
LSTM = "LSTM (one-step head)"


def _plt() -> Any:
    """``matplotlib.pyplot`` on the file-only Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _three(
    path: Path, title: str, x: NDArray, curves: dict[str, NDArray], xlabel: str, log: bool = False
) -> None:
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for c, ax in enumerate(axes):
        for label, y in curves.items():
            ax.plot(x, y[:, c] * _TO_REPORT[c], label=label, lw=1.0)
        ax.set_ylabel(CHANNELS[c])
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel(xlabel)
    fig.tight_layout()
    save_png(fig, path, dpi=90)
    plt.close(fig)


def write_figures(
    out: Path,
    times: NDArray,
    knox: NDArray,
    ss5: NDArray,
    n_train: int,
    window: int,
    sets: dict[str, tuple[NDArray, NDArray]],
    preds: dict[str, dict[str, NDArray]],
) -> list[Path]:
    """Write fig2 … fig7 into ``out``; returns the paths."""
    paths = [
        out / f"fig{k}_{name}.png"
        for k, name in zip(
            range(2, 8),
            (
                "knox_model",
                "train_fit",
                "test_fit",
                "sea_state_5_model",
                "sea_state_5_prediction",
                "sea_state_5_abs_error",
            ),
        )
    ]
    _three(paths[0], "Fig. 2: Knox-class composite sine model", times, {"model": knox}, "t (s)")
    idx_tr = np.arange(window, n_train)
    _three(
        paths[1],
        "Fig. 3: training set, one-step LSTM",
        idx_tr + 1,
        {"true": sets["knox train"][1], "LSTM": preds["knox train"][LSTM]},
        "sample",
    )
    idx_te = np.arange(n_train, len(times))
    _three(
        paths[2],
        "Fig. 4: test set, one-step LSTM",
        idx_te + 1,
        {"true": sets["knox test"][1], "LSTM": preds["knox test"][LSTM]},
        "sample",
    )
    _three(paths[3], "Fig. 5: sea-state-5 representative model", times, {"model": ss5}, "t (s)")
    idx_ss = np.arange(window, len(times))
    truth = sets["sea_state_5_paper"][1]
    _three(
        paths[4],
        "Fig. 6: sea state 5, Knox-trained LSTM (samples 41-2000)",
        idx_ss + 1,
        {"true": truth, "LSTM": preds["sea_state_5_paper"][LSTM]},
        "sample",
    )
    errs = {
        name: np.abs(p - truth)
        for name, p in preds["sea_state_5_paper"].items()
        if name != "persistence"
    }
    errs = {k: np.maximum(v, 1e-9) for k, v in errs.items()}
    _three(
        paths[5],
        "Fig. 7: absolute error, sea state 5 (log scale)",
        idx_ss + 1,
        errs,
        "sample",
        log=True,
    )
    return paths
