"""Figures of the wind component: the airwake over the deck, the Dryden spectra, and
station-keeping over the pad in 0, 20 and 35 kn of wind over the deck.

Writes ``docs/wind/airwake.png`` (velocity deficit and turbulence intensity behind the
hangar, side view in a head wind and plan view with the wind 30° on the starboard bow),
``docs/wind/gusts.png`` (Welch spectra of the gusts against the Dryden forms, and the
wind a UAV hovering over the pad feels) and ``docs/wind/station_keeping.png`` (the UAV
holding 4 m above a still pad with the env's controller, the air force of
:func:`ship_landing_env.sim.wind.air_force` applied as the env would apply it).

Run: ``python -m scripts.studies.wind_figures``; ``--help`` lists the options.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.figures import save_png  # noqa: E402
from ship_landing_env.deck.kinematics import deck_pose  # noqa: E402
from ship_landing_env.envs.geometry import attitude_from_rotation, transpose_times  # noqa: E402
from ship_landing_env.sim.airwake import Airwake, DrydenGust  # noqa: E402
from ship_landing_env.sim.controller import InnerController  # noqa: E402
from ship_landing_env.sim.vehicle import load_vehicle_params  # noqa: E402
from ship_landing_env.sim.wind import KNOT_MPS, Wind, air_force, body_air_velocity  # noqa: E402
from ship_landing_env.sim.world import PHYSICS_HZ, World  # noqa: E402


@dataclass
class Args:
    """Draw docs/wind/*.png."""

    seed: int = 1
    """Seed of the gusts."""
    wind_kn: tuple[float, ...] = (0.0, 20.0, 35.0)
    """Head winds over the deck of the station-keeping runs (kn)."""
    seconds: float = 60.0
    """Length of each station-keeping run (s)."""
    grid_m: float = 0.25
    """Spacing of the airwake maps (m)."""
    psd_samples: int = 2**16
    """Gust samples behind the spectra."""
    out_dir: Path = field(default_factory=lambda: ROOT / "docs" / "wind")
    """Folder to write the figures to."""


def _hangar(ax, plan: bool) -> None:
    from matplotlib.patches import Rectangle

    xy, w, h = ((12.0, -6.0), 12.0, 12.0) if plan else ((12.0, 0.0), 12.0, 6.0)
    ax.add_patch(Rectangle(xy, w, h, color="0.4"))
    if not plan:
        ax.add_patch(Rectangle((-10.0, -1.0), 130.0, 1.0, color="0.7"))
    ax.plot(0.0, 0.0, "k^" if not plan else "kx", ms=8)
    ax.set_xlim(30.0, -30.0)  # bow to the left, as seen from starboard / from above
    ax.set_aspect("equal")


def airwake_figure(args: Args, plt) -> Path:
    fig, axes = plt.subplots(2, 2, figsize=(14, 8.5), constrained_layout=True)
    xs = np.arange(-30.0, 30.0 + 1e-9, args.grid_m)
    side = np.arange(0.0, 18.0 + 1e-9, args.grid_m)
    across = np.arange(-18.0, 18.0 + 1e-9, args.grid_m)
    cases = (
        (0.0, "head wind", side, "z (m)"),
        (-30.0, "30° on the starboard bow", across, "y (m)"),
    )
    for row, (angle, label, ys, ylab) in enumerate(cases):
        wake = Airwake(15.0, math.radians(angle))
        plan = row == 1
        pts = [(x, y, 3.0) if plan else (x, 0.0, y) for y in ys for x in xs]
        d = np.array([wake.deficit(p) for p in pts]).reshape(len(ys), len(xs))
        ti = np.array([wake.at(*p)[3] for p in pts]).reshape(len(ys), len(xs))
        for ax, data, title, cmap, lim in (
            (axes[row, 0], d, "deficit 1 − u/V", "RdBu_r", (-0.3, 1.2)),
            (axes[row, 1], ti, "turbulence intensity σ/V", "magma_r", (0.0, 0.3)),
        ):
            im = ax.pcolormesh(xs, ys, data, cmap=cmap, vmin=lim[0], vmax=lim[1], shading="auto")
            if data is d:
                ax.contour(xs, ys, data, levels=[0.5, 1.0], colors="k", linewidths=0.8)
            _hangar(ax, plan)
            ax.set_xlabel("x (m, pad frame; hangar 12–24 m)")
            ax.set_ylabel(ylab)
            where = "plan, 3 m above the deck" if plan else "centre line"
            ax.set_title(f"{title}: {label} ({where})")
            fig.colorbar(im, ax=ax, shrink=0.85)
    fig.suptitle(
        "Airwake model behind the hangar, wind over the deck 15 m/s (contours: deficit 0.5 and"
        " 1 = stalled; ▲/× the pad; bow to the left)"
    )
    out = args.out_dir / "airwake.png"
    save_png(fig, out, dpi=80)
    plt.close(fig)
    return out


def _welch(x: np.ndarray, fs: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    w = np.hanning(n)
    segs = np.lib.stride_tricks.sliding_window_view(x, n)[:: n // 2]
    spec = np.abs(np.fft.rfft((segs - segs.mean(axis=1, keepdims=True)) * w, axis=1)) ** 2
    return np.fft.rfftfreq(n, 1.0 / fs), 2.0 * spec.mean(axis=0) / (fs * (w * w).sum())


def gust_figure(args: Args, plt) -> Path:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 4.8), constrained_layout=True)
    v, dt, l_uv, l_w = 10.0, 1.0 / 30.0, 67.0, 10.0
    gust = DrydenGust(np.random.default_rng(args.seed))
    out = np.array([gust.step(v * dt, l_uv, l_w) for _ in range(args.psd_samples)])
    for k, (name, length) in enumerate((("u", l_uv), ("v", l_uv), ("w", l_w))):
        f, psd = _welch(out[:, k], 1.0 / dt, 2048)
        x = 2 * np.pi * f * length / v
        model = (
            4 * length / v / (1 + x * x)
            if k == 0
            else 2 * length / v * (1 + 3 * x * x) / (1 + x * x) ** 2
        )
        line = ax.loglog(f[1:], psd[1:], lw=0.8, alpha=0.7, label=f"{name} (Welch)")[0]
        ax.loglog(f[1:], model[1:], "--", color=line.get_color(), lw=1.6, label=f"{name}: |H(jω)|²")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of the unit gust (1/Hz)")
    ax.set_title(f"Dryden gusts at V = {v:g} m/s, L_u = L_v = {l_uv:g} m, L_w = {l_w:g} m")
    ax.legend(ncol=2, fontsize=8)
    wind = Wind({"speed_kn": 20.0, "direction_deg": 0.0})
    wind.reset(np.random.default_rng(args.seed), 10 * KNOT_MPS, 0.0)
    t = np.arange(0.0, 60.0, 1 / 30)
    trace = np.array([wind.velocity_at(s, (0.0, 0.0, 3.0)) for s in t])
    for k, name in enumerate(("x (fwd)", "y (port)", "z (up)")):
        bx.plot(t, trace[:, k], lw=0.9, label=name)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("air velocity (m/s)")
    bx.set_title("Wind 3 m above the pad: 20 kn head wind + 10 kn ship speed, airwake on")
    bx.legend()
    save_png(fig, path := args.out_dir / "gusts.png", dpi=80)
    plt.close(fig)
    return path


def station_keeping(wind_kn: float, args: Args) -> tuple[np.ndarray, np.ndarray]:
    """Hold 4 m above a still pad for ``args.seconds``; (t, horizontal and vertical error)."""
    params = load_vehicle_params()
    world, ctrl = World(params), InnerController(params)
    spec = None if wind_kn == 0.0 else {"speed_kn": wind_kn}
    wind, target, sub = Wind(spec), (0.0, 0.0, 4.0), PHYSICS_HZ // 30
    try:
        world.set_deck(deck_pose((0.0,) * 6))
        world.reset_uav(target, 0.0)
        wind.reset(np.random.default_rng(args.seed), 0.0, 0.0)
        n = int(args.seconds * 30)
        err = np.zeros((n, 2))
        for k in range(n):
            s = world.uav_state()
            e = [p - q for p, q in zip(s.position, target)]
            err[k] = math.hypot(e[0], e[1]), e[2]
            cx, cy, cz = (max(-2.0, min(2.0, -0.8 * c)) for c in e)  # position P-loop
            att, rates = (
                attitude_from_rotation(s.rotation),
                transpose_times(s.rotation, s.angular_velocity),
            )
            rotor, tilt = ctrl.command(
                (cx, cy, cz), 0.0, s.velocity, (0.0, 0.0, 0.0), 0.0, att, rates, world.tilt
            )
            air = wind.velocity_at(k / 30, s.position)
            force = air_force(
                body_air_velocity(s.rotation, s.velocity, air),
                world.rotor_speeds,
                world.tilt,
                params,
            )
            world.step(rotor, tilt, force, sub, None)
    finally:
        world.close()
    return np.arange(n) / 30, err


def station_figure(args: Args, plt) -> Path:
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(12, 6), sharex=True, constrained_layout=True)
    for kn in args.wind_kn:
        t, err = station_keeping(kn, args)
        rms = math.sqrt(float(np.mean(err[:, 0] ** 2)))
        ax.plot(t, err[:, 0], lw=0.9, label=f"{kn:g} kn (rms {rms:.2f} m)")
        bx.plot(t, err[:, 1], lw=0.9, label=f"{kn:g} kn")
    ax.set_ylabel("horizontal error (m)")
    bx.set_ylabel("height error (m)")
    bx.set_xlabel("t (s)")
    ax.set_title(
        "Station-keeping 4 m above a still pad, head wind over the deck (MIL turbulence, airwake),"
        " position P-loop on the env's controller"
    )
    ax.legend()
    save_png(fig, path := args.out_dir / "station_keeping.png", dpi=80)
    plt.close(fig)
    return path


def main(args: Args) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out_dir.mkdir(parents=True, exist_ok=True)
    paths = [airwake_figure(args, plt), gust_figure(args, plt), station_figure(args, plt)]
    print(*paths, sep="\n")
    return paths


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
