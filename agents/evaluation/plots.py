"""Plots of evaluated episodes, a summary chart comparing policies, and the
operating-envelope diagrams (:mod:`agents.evaluation.envelope` computes them).

Every plot has a builder that returns a matplotlib ``Figure`` (Agg canvas,
constrained layout, so no text leaves the figure) and a ``plot_*`` function that
writes it as a PNG. No pyplot state is used, so building figures in a worker or
a test changes no global backend.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.evaluation.run import EpisodeTrace
from agents.evaluation.scoring import OUTCOMES, PolicySummary
from agents.figures import save_png
from ship_landing_env.deck.rest import model_rest_periods
from ship_landing_env.sim.wind import KNOT_MPS

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from agents.evaluation.envelope import Envelope

__all__ = [
    "COMMIT_LABEL",
    "TOUCHDOWN_LABEL",
    "WIND_CELLS_LABEL",
    "CALM_LABEL",
    "boundary_edges",
    "episode_figure",
    "overview_figure",
    "plot_episode",
    "plot_files",
    "plot_overview",
    "plot_polar",
    "plot_summary",
    "polar_figure",
    "summary_figure",
]

COMMIT_LABEL = "commit (descent starts)"
TOUCHDOWN_LABEL = "touchdown"
WIND_CELLS_LABEL = "wind cells"
"""Label of the bar container of an envelope diagram's wedges (speed > 0 kn)."""
CALM_LABEL = "calm"
"""Label of the bar container of the disc of the 0-kn cells (or of a grid without wind)."""
SINGLE_DIRECTION_WIDTH_DEG = 30.0
"""Wedge width of a grid with one wind direction (no spacing to take it from)."""


def _figure(width_in: float, height_in: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path | str, dpi: int) -> Path:
    """Write one figure as a PNG (creating the folder)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, path, dpi=dpi)
    return path


def _short_name(name: str, keep: int = 40) -> str:
    """A long path-like name cut to its last two parts (``…/run_3/best.zip``)."""
    if len(name) <= keep or "/" not in name:
        return name
    return "…/" + "/".join(name.split("/")[-2:])


def _fit(text: str, width_in: float, fontsize: float) -> str:
    """``text`` with long paths shortened, wrapped to lines that fit ``width_in``."""
    chars = max(20, int(width_in * 72 / (0.6 * fontsize)))
    words = [_short_name(w) for w in text.split(" ")]
    return textwrap.fill(" ".join(words), chars, break_long_words=True, break_on_hyphens=False)


# --- one episode ---------------------------------------------------------------------


def episode_figure(trace: EpisodeTrace, title: str) -> Figure:
    """Deck heave, pitch and roll (the forecast at commit dashed), the pad's vertical
    speed, the UAV's height over the pad, its sink rate relative to the pad with the
    hard-landing limit, and the wind over the deck; rest periods shaded, the commit
    and the touchdown as vertical lines (named in the figure's legend)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    t_end = max(trace.time_s[-1] if trace.time_s else 1.0, 1.0)
    if trace.touchdown_time_s is not None:
        t_end = max(t_end, trace.touchdown_time_s)
    span = t_end + 5.0
    model, t0, lim = trace.deck, trace.deck_t0_s, trace.criteria
    times, _, periods = model_rest_periods(model, span, lim, trace.lever_arm, dt=0.05, t0=t0)
    motion = model.motion(times)
    rel = times - t0
    fig = _figure(10.0, 14.0)
    axes = fig.subplots(7, 1, sharex=True)
    labels = ("deck heave (m)", "deck pitch (°)", "deck roll (°)")
    conv = (1.0, 180 / math.pi, 180 / math.pi)
    fc = trace.forecast_at_commit
    for c, ax in enumerate(axes[:3]):
        ax.plot(rel, motion[:, c] * conv[c], color="C0", lw=1.2, label="true deck")
        if fc is not None and trace.commit_time_s is not None:
            k = np.arange(fc.shape[0]) + 1.0
            tf = trace.commit_time_s - trace.forecast_age_s + k * trace.forecast_dt_s
            ax.plot(tf, fc[:, c] * conv[c], "--", color="C1", lw=1.2, label="forecast at commit")
        ax.set_ylabel(labels[c])
    for ax, limit in ((axes[1], lim.max_pitch_rad), (axes[2], lim.max_roll_rad)):
        for sign in (1, -1):
            ax.axhline(sign * math.degrees(limit), color="grey", lw=0.6, ls=":")
    axes[0].legend(loc="upper right", fontsize=8)

    ax = axes[3]
    ax.plot(rel, model.pad_vertical_velocity(times, trace.lever_arm), color="C4", lw=1.2,
            label="pad point")  # fmt: skip
    v_rest = lim.max_pad_vertical_speed_mps
    ax.axhline(v_rest, color="grey", lw=0.6, ls=":", label=f"rest limit ±{v_rest:g} m/s")
    ax.axhline(-v_rest, color="grey", lw=0.6, ls=":")
    ax.set_ylabel("pad vertical\nspeed (m/s, + up)")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[4]
    ax.plot(trace.time_s, trace.height_over_pad_m, color="C2", lw=1.2, label="UAV height")
    ax.axhline(trace.touchdown_height_m, color="grey", lw=0.6, ls=":", label="gear on deck")
    ax.set_ylabel("UAV height\nover pad (m)")
    ax.legend(loc="upper right", fontsize=8)

    _sink_panel(axes[5], trace)
    _wind_panel(axes[6], trace)
    axes[6].set_xlabel("episode time (s)")

    for a in axes:
        for s, e in periods:
            a.axvspan(s - t0, e - t0, color="green", alpha=0.12, lw=0)
        if trace.commit_time_s is not None:
            a.axvline(trace.commit_time_s, color="C1", lw=0.8, gid="commit")
        if trace.touchdown_time_s is not None:
            a.axvline(trace.touchdown_time_s, color="red", lw=1.0, gid="touchdown")
    handles: list[Any] = [Patch(color="green", alpha=0.25, label="deck at rest")]
    if trace.commit_time_s is not None:
        handles.append(Line2D([], [], color="C1", lw=0.8, label=COMMIT_LABEL))
    if trace.touchdown_time_s is not None:
        handles.append(Line2D([], [], color="red", lw=1.0, label=TOUCHDOWN_LABEL))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=9)
    td = "" if trace.touchdown_time_s is None else f", touchdown at {trace.touchdown_time_s:.1f} s"
    fig.suptitle(_fit(f"{title}: {trace.outcome or 'no outcome'}{td}", 10.0, 11), fontsize=11)
    axes[6].set_xlim(0.0, span)
    return fig


def _sink_panel(ax: Any, trace: EpisodeTrace) -> None:
    """The observed sink rate relative to the pad, the hard-landing limit and the
    judged touchdown value."""
    n = min(len(trace.time_s), len(trace.sink_rate_mps))
    ax.plot(trace.time_s[:n], trace.sink_rate_mps[:n], color="C3", lw=1.0,
            label="UAV sink rate (observed)")  # fmt: skip
    if trace.max_sink_rate_mps is not None:
        ax.axhline(trace.max_sink_rate_mps, color="red", lw=1.0, ls="--", gid="sink_limit",
                   label=f"hard-landing limit {trace.max_sink_rate_mps:g} m/s")  # fmt: skip
    if trace.touchdown_sink_rate_mps is not None and trace.touchdown_time_s is not None:
        judged = f"judged at touchdown {trace.touchdown_sink_rate_mps:.2f} m/s"
        ax.plot([trace.touchdown_time_s], [trace.touchdown_sink_rate_mps], "o", color="black",
                ms=4, label=judged)  # fmt: skip
    ax.set_ylabel("sink rate rel. pad\n(m/s, + down)")
    ax.legend(loc="upper left", fontsize=8)


def _wind_panel(ax: Any, trace: EpisodeTrace) -> None:
    """The anemometer's wind over the deck (kn), or "no wind"."""
    n = min(len(trace.time_s), len(trace.wind_over_deck_mps), len(trace.wind_from_deg))
    if not trace.has_wind or n == 0:
        ax.text(0.5, 0.5, "no wind (this environment has no wind over the deck)",
                transform=ax.transAxes, ha="center", va="center", fontsize=9,
                color="grey")  # fmt: skip
        ax.set_yticks([])
        ax.set_ylabel("wind over\nthe deck")
        return
    d = np.radians(trace.wind_from_deg[:n])
    mean_from = math.degrees(math.atan2(float(np.mean(np.sin(d))), float(np.mean(np.cos(d)))))
    speed_kn = np.asarray(trace.wind_over_deck_mps[:n]) / KNOT_MPS
    ax.plot(trace.time_s[:n], speed_kn, color="C9", lw=1.0,
            label=f"anemometer, mean from {mean_from:.0f}° (+ port)")  # fmt: skip
    ax.set_ylim(0.0, max(1.0, 1.25 * float(np.max(speed_kn))))
    ax.set_ylabel("wind over\nthe deck (kn)")
    ax.legend(loc="upper left", fontsize=8)


def plot_episode(trace: EpisodeTrace, title: str, path: Path) -> Path:
    """Write :func:`episode_figure` to ``path`` (PNG)."""
    return _save(episode_figure(trace, title), path, dpi=90)


# --- comparing policies --------------------------------------------------------------


def summary_figure(summaries: Sequence[PolicySummary]) -> Figure:
    """Success rate with Wilson 95 % intervals (the value above each interval), and
    the outcome mix, per policy."""
    names = [_short_name(f"{s.policy}", 32) + f" ({s.env.split('/')[-1]})" for s in summaries]
    x = np.arange(len(summaries))
    rate = np.array([100 * s.success_rate for s in summaries])
    # error bar lengths, never negative (matplotlib rejects that), even for a
    # summary whose interval misses its rate by rounding
    lo = np.clip(rate - np.array([100 * s.success_ci95[0] for s in summaries]), 0.0, None)
    hi = np.clip(np.array([100 * s.success_ci95[1] for s in summaries]) - rate, 0.0, None)
    fig = _figure(13.0, 5.5)
    a1, a2 = fig.subplots(1, 2)
    a1.bar(x, rate, color="C0", yerr=[lo, hi], capsize=4, label="success")
    a1.set_xticks(x, names, fontsize=8, rotation=40, ha="right")
    a1.set_ylabel("landing success (%)")
    a1.set_ylim(0, 118)
    a1.set_yticks(np.arange(0, 101, 20))
    a1.set_title("success rate, Wilson 95 % interval")
    for xi, r, h in zip(x, rate, hi):
        # above the interval's upper cap, so the number never sits on the error bar
        a1.annotate(f"{r:.1f}", (xi, r + h), xytext=(0, 4), textcoords="offset points",
                    ha="center", va="bottom", fontsize=8, gid="value")  # fmt: skip
    bottom = np.zeros(len(summaries))
    for k, outcome in enumerate(OUTCOMES):
        frac = np.array([s.outcomes.get(outcome, 0) / max(1, s.episodes) for s in summaries])
        if not np.any(frac):
            continue
        a2.bar(x, 100 * frac, bottom=bottom, color=f"C{k}", label=outcome)
        bottom += 100 * frac
    a2.set_xticks(x, names, fontsize=8, rotation=40, ha="right")
    a2.set_ylabel("episodes (%)")
    a2.set_title("outcomes")
    a2.set_ylim(0, 125)
    a2.set_yticks(np.arange(0, 101, 20))
    a2.legend(fontsize=7, loc="upper center", ncol=4)
    return fig


def plot_summary(summaries: Sequence[PolicySummary], path: Path) -> Path:
    """Write :func:`summary_figure` to ``path`` (PNG)."""
    return _save(summary_figure(summaries), path, dpi=90)


# --- operating envelope ----------------------------------------------------------------


def _direction_spans(dirs: Sequence[float]) -> list[tuple[float, float]]:
    """Each sampled direction's wedge (lo, hi) in degrees: centred on it, as wide as
    the smallest spacing of the sampled directions (cyclic), so no wedge covers a
    direction that was not sampled; one direction gets
    :data:`SINGLE_DIRECTION_WIDTH_DEG`."""
    n = len(dirs)
    if n == 0:
        return []
    if n == 1:
        w = SINGLE_DIRECTION_WIDTH_DEG
    else:
        w = min((dirs[(k + 1) % n] - dirs[k]) % 360.0 or 360.0 for k in range(n))
    return [(d - w / 2, d + w / 2) for d in dirs]


def _angular_cells(dirs: Sequence[float]) -> list[tuple[float, float, int | None]]:
    """The circle cut into the wedges of :func:`_direction_spans` (their index) and
    the gaps between them (``None``), in order, for the boundary."""
    spans = _direction_spans(dirs)
    if not spans:
        return [(0.0, 360.0, None)]
    out: list[tuple[float, float, int | None]] = []
    for k, (lo, hi) in enumerate(spans):
        out.append((lo, hi, k))
        nxt = spans[(k + 1) % len(spans)][0] + (360.0 if k == len(spans) - 1 else 0.0)
        if nxt > hi + 1e-9:
            out.append((hi, nxt, None))
    return out


def _speed_edges(speeds: Sequence[float]) -> np.ndarray:
    """Ring edges in kn, half-way between speeds; the first ring starts at 0 kn
    when its speed is 0 (or within half a gap of it)."""
    if not speeds:
        return np.array([0.0, 1.0])
    v = np.asarray(speeds, dtype=float)
    if len(v) == 1:
        half = max(5.0, 0.25 * v[0])
        return np.array([max(0.0, v[0] - half), v[0] + half])
    mid = (v[1:] + v[:-1]) / 2
    first = max(0.0, v[0] - (v[1] - v[0]) / 2)
    return np.concatenate([[first], mid, [v[-1] + (v[-1] - v[-2]) / 2]])


def boundary_edges(ok: np.ndarray, inner_radius: float = 0.0) -> set[tuple[str, int, int]]:
    """The edges between accepted and other cells of a polar grid ``ok[direction,
    speed]`` (bool; directions cyclic): ``("radial", i, j)``, the side between
    direction cells ``i`` and ``i + 1`` on ring ``j``; ``("arc", i, j)``, ring edge
    ``j`` (0 the inner, ``n_speeds`` the outer) across direction cell ``i``. The
    grid's own rim bounds accepted cells on it; the centre does not."""
    ok = np.asarray(ok, dtype=bool)
    nd, ns = ok.shape
    edges: set[tuple[str, int, int]] = set()
    for i in range(nd):
        for j in range(ns):
            if not ok[i, j]:
                continue
            if (j == 0 and inner_radius > 0) or (j > 0 and not ok[i, j - 1]):
                edges.add(("arc", i, j))
            if j == ns - 1 or not ok[i, j + 1]:
                edges.add(("arc", i, j + 1))
            if nd > 1:
                if not ok[(i + 1) % nd, j]:
                    edges.add(("radial", i, j))
                if not ok[(i - 1) % nd, j]:
                    edges.add(("radial", (i - 1) % nd, j))
    return edges


def _draw_polar(ax: Any, envelope: Envelope, policy: str, sea_state: int, small: bool) -> int:
    """One SHOL-style diagram on polar axes ``ax``: a wedge per sampled (speed > 0,
    direction) cell, one disc for the 0-kn cells (pooled: calm has no direction);
    returns the accepted cells."""
    import matplotlib as mpl

    cfg = envelope.config
    g = cfg.grid
    rates = envelope.rates(policy, sea_state)
    cmap = mpl.colormaps["RdYlGn"]
    ax.set_theta_zero_location("N")  # the bow up
    ax.set_theta_direction(1)  # counter-clockwise: 90° is wind from port (WindSpec)
    speeds = g.wind_speeds_kn
    r_edges = _speed_edges(speeds)
    r_max = float(r_edges[-1])
    calm = not g.has_wind or speeds[0] == 0.0  # ring 0 is one disc
    annotate = rates.size <= 72

    def colour(rate: float) -> Any:
        return "#d9d9d9" if np.isnan(rate) else cmap(float(rate))

    def label(th: float, r: float, rate: float, size: float) -> None:
        if annotate and not np.isnan(rate):
            text = f"{100 * rate:.0f}" if g.has_wind else f"{100 * rate:.0f} %"
            ax.text(th, r, text, ha="center", va="center", fontsize=size)

    calm_rate = math.nan
    if calm:
        col = rates[:, 0]
        calm_rate = float(np.mean(col[~np.isnan(col)])) if np.any(~np.isnan(col)) else math.nan
        r1 = float(r_edges[1])
        ax.bar(0.0, r1, width=2 * math.pi, bottom=0.0, color=colour(calm_rate),
               linewidth=0.0, label=CALM_LABEL)  # fmt: skip
        label(0.0, 0.0, calm_rate, (5 if small else 7) if g.has_wind else (12 if small else 18))
    spans = _direction_spans(g.wind_directions_deg)
    th, height, width, bottom, colours = [], [], [], [], []
    for i, (lo, hi) in enumerate(spans):
        for j in range(1 if calm else 0, len(speeds)):
            th.append(math.radians((lo + hi) / 2))
            height.append(r_edges[j + 1] - r_edges[j])
            width.append(math.radians(hi - lo))
            bottom.append(r_edges[j])
            colours.append(colour(rates[i, j]))
            r_mid = (r_edges[j] + r_edges[j + 1]) / 2
            if r_mid * math.radians(hi - lo) > 0.07 * r_max:  # room for the number
                label(th[-1], r_mid, rates[i, j], 5 if small else 7)
    if th:
        ax.bar(th, height, width=width, bottom=bottom, color=colours, edgecolor="white",
               linewidth=0.5, label=WIND_CELLS_LABEL)  # fmt: skip
    ok = np.nan_to_num(rates, nan=-1.0) >= cfg.threshold - 1e-12  # per cell, as the table
    drawn = ok.copy()
    if calm:
        drawn[:, 0] = not math.isnan(calm_rate) and calm_rate >= cfg.threshold - 1e-12
    _outline(ax, drawn, g.wind_directions_deg, r_edges, calm)
    ax.set_ylim(0.0, r_max)
    if g.has_wind:
        ax.set_yticks(list(speeds))
        ax.set_yticklabels([f"{v:g} kn" for v in speeds], fontsize=5 if small else 6.5, alpha=0.8)
        ax.set_rlabel_position(180.0 + (spans[0][1] - spans[0][0]) / 2)  # aft, on a side
        ticks = np.arange(0, 360, 30)
        names = {0: "0° bow", 90: "90° port", 180: "180° stern", 270: "270° stbd"}
        ax.set_xticks(np.radians(ticks), [names.get(int(t), f"{t}°") for t in ticks])
    else:
        ax.set_yticks([])
        ax.set_xticks([])
    ax.tick_params(axis="x", labelsize=6 if small else 8)
    ax.grid(alpha=0.3)
    return int(ok.sum())


def _outline(
    ax: Any, ok: np.ndarray, dirs: Sequence[float], r_edges: np.ndarray, calm: bool
) -> None:
    """The boundary of the accepted cells in black, on one cyclic grid of the wedges
    and the gaps between them (never accepted; only the calm disc, ring 0 when
    ``calm``, spans them)."""
    cells = _angular_cells(dirs)
    grid = np.zeros((len(cells), ok.shape[1]), dtype=bool)
    for a, (_, _, k) in enumerate(cells):
        if k is not None:
            grid[a] = ok[k]
        elif calm:
            grid[a, 0] = ok[0, 0]
    for kind, i, j in sorted(boundary_edges(grid, float(r_edges[0]))):
        lo, hi, _ = cells[i]
        if kind == "arc":
            th = np.radians(np.linspace(lo, hi, 32))
            ax.plot(th, np.full_like(th, r_edges[j]), color="black", lw=2.0)
        else:
            ax.plot(np.radians([hi, hi]), [r_edges[j], r_edges[j + 1]], color="black", lw=2.0)


def _title(envelope: Envelope, policy: str, sea_state: int, n_ok: int) -> str:
    n = int(np.sum(~np.isnan(envelope.rates(policy, sea_state))))
    thr = 100 * envelope.config.threshold
    return f"{_short_name(policy)}, sea state {sea_state}: {n_ok} of {n} cells ≥ {thr:g} %"


def _colorbar(fig: Figure, axes: Any, shrink: float) -> None:
    import matplotlib as mpl

    sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(0, 100), cmap="RdYlGn")
    fig.colorbar(sm, ax=axes, shrink=shrink, label="landing success rate (%)")


def polar_figure(envelope: Envelope, policy: str, sea_state: int) -> Figure:
    """A SHOL-style diagram: angle = the direction the wind comes from, relative to
    the bow (up), positive to port (left); radius = wind speed (kn); a wedge per
    sampled cell coloured by success rate (grey: not scored), one disc for 0 kn;
    the boundary of the cells reaching the threshold in black."""
    fig = _figure(6.4, 6.4)
    ax = fig.add_subplot(projection="polar")
    n_ok = _draw_polar(ax, envelope, policy, sea_state, small=False)
    cfg = envelope.config
    ax.set_title(_fit(_title(envelope, policy, sea_state, n_ok), 5.0, 10), fontsize=10, pad=14)
    where = (
        "radius: true wind speed (kn); angle: wind from, ° off the bow (up), + to port "
        "(left); 0 kn: one disc, its cells pooled"
        if cfg.grid.has_wind
        else "no wind axes: one cell per sea state"
    )
    foot = (
        f"{cfg.env_id}, {cfg.episodes} episodes per cell, seed {cfg.seed}; {where}; black: "
        f"boundary of the cells with success ≥ {100 * cfg.threshold:g} %; numbers: success %"
    )
    fig.supxlabel(_fit(foot, 6.2, 7), fontsize=7)
    _colorbar(fig, ax, shrink=0.7)
    return fig


def plot_polar(envelope: Envelope, policy: str, sea_state: int, path: Path | str) -> Path:
    """Write :func:`polar_figure` to ``path`` (PNG)."""
    return _save(polar_figure(envelope, policy, sea_state), path, dpi=110)


def overview_figure(envelope: Envelope) -> Figure:
    """Every policy (columns) and sea state (rows) in one figure."""
    cfg = envelope.config
    rows, cols = len(cfg.grid.sea_states), len(cfg.policies)
    width = 3.7 * cols + 1.4
    fig = _figure(width, 3.6 * rows + 0.8)
    axes = fig.subplots(rows, cols, subplot_kw={"projection": "polar"}, squeeze=False)
    for r, s in enumerate(cfg.grid.sea_states):
        for k, p in enumerate(cfg.policies):
            n_ok = _draw_polar(axes[r, k], envelope, p, s, small=True)
            axes[r, k].set_title(_fit(_title(envelope, p, s, n_ok), 3.2, 7), fontsize=7, pad=8)
    title = (
        f"{cfg.env_id}: landing success by sea state"
        + (" and true wind" if cfg.grid.has_wind else "")
        + f" ({cfg.episodes} episodes per cell, seed {cfg.seed}); black: success ≥ "
        f"{100 * cfg.threshold:g} %"
    )
    fig.suptitle(_fit(title, width, 8), fontsize=8)
    _colorbar(fig, axes, shrink=0.7 if rows > 1 else 0.9)
    return fig


def plot_overview(envelope: Envelope, path: Path | str) -> Path:
    """Write :func:`overview_figure` to ``path`` (PNG)."""
    return _save(overview_figure(envelope), path, dpi=110)


def plot_files(envelope: Envelope, folder: Path | str) -> list[Path]:
    """Write one polar plot per policy and sea state, and the overview, to ``folder``."""
    folder = Path(folder)
    out = []
    for p in envelope.config.policies:
        stem = Path(p).stem if ("/" in p or p.endswith(".zip")) else p
        for s in envelope.config.grid.sea_states:
            out.append(plot_polar(envelope, p, s, folder / f"envelope_{stem}_ss{s}.png"))
    out.append(plot_overview(envelope, folder / "envelope.png"))
    return out
