"""Ship airwake: deficit behind the hangar, its decay, the wind-over-deck angle, turbulence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ship_landing_env.sim.airwake import (
    Airwake,
    AirwakeParams,
    WindOverDeck,
    mean_velocity,
    turbulence_intensity,
)

H = 6.0  # hangar height; its aft face is at x = 12 m, the pad at x = 0
V = 15.0


def head(v: float = V) -> Airwake:
    return Airwake(v, 0.0)


def test_deficit_at_hangar_height_is_at_most_half() -> None:
    wake = head()
    xs = np.linspace(11.9, -40.0, 300)  # from just behind the hangar face to far aft
    for z in (H, 1.1 * H, 1.3 * H):
        deficits = [wake.deficit((x, y, z)) for x in xs for y in (-3.0, 0.0, 3.0)]
        assert max(deficits) <= 0.5 + 1e-9
    assert wake.deficit((11.9, 0.0, H)) > 0.45  # about half the free stream at the roof edge


def test_deficit_decays_with_height() -> None:
    wake = head()
    for x in (6.0, 0.0, -6.0):
        d = [wake.deficit((x, 0.0, z)) for z in (0.5 * H, H, 1.5 * H, 2.0 * H, 3.0 * H)]
        assert all(a > b for a, b in zip(d, d[1:-1])), (x, d)
        assert d[-1] < 1e-3


def test_deficit_decays_aft_of_reattachment() -> None:
    wake = head()
    for z in (1.0, 0.5 * H, H):
        d = [wake.deficit((x, 0.0, z)) for x in (0.0, -6.0, -12.0, -24.0, -48.0)]
        assert all(a > b for a, b in zip(d, d[1:])), (z, d)
    assert wake.deficit((0.0, 0.0, 1.0)) > 0.3  # the pad, two hangar heights aft, is in it


def test_recirculation_zone_behind_the_hangar_face() -> None:
    """Reverse flow near the deck within about one and a half hangar heights of the face,
    forward flow aft of reattachment, and downwash towards it."""
    wake = head()
    u_near = [
        mean_velocity((12.0 - xi, 0.0, 0.5), WindOverDeck(V, 0.0, 0.0))[0] for xi in (3, 5, 7)
    ]
    assert all(u > 0.0 for u in u_near)  # the air moves aft (−x) in the free stream: u < 0
    u_far = wake.at(12.0 - 1.5 * H - 3.0, 0.0, 0.5)[0]
    assert u_far < 0.0
    w = [wake.at(x, 0.0, 0.7 * H)[2] for x in (12.0, 3.0, -20.0)]
    assert w[1] < -0.1 * V and abs(w[0]) < abs(w[1]) and abs(w[2]) < abs(w[1])


def test_far_field_is_the_free_stream() -> None:
    wod = WindOverDeck(12.0, math.radians(20.0), 3.0)
    u, v, w = mean_velocity((-30.0, 0.0, 40.0), wod)
    assert (u, v, w) == pytest.approx((*wod.velocity, 0.0))
    assert turbulence_intensity((0.0, 0.0, 40.0), wod) < 1e-12
    assert Airwake(0.0, 0.0).at(0.0, 0.0, 2.0) == (0.0, 0.0, 0.0, 0.0)


def test_much_weaker_from_astern() -> None:
    head_wake, astern = head(), Airwake(V, math.pi)
    pts = [(x, y, z) for x in (6.0, 0.0, -6.0) for y in (-3.0, 0.0, 3.0) for z in (1.0, 3.0, 6.0)]
    d_head = np.array([head_wake.deficit(p) for p in pts])
    d_astern = np.array([astern.deficit(p) for p in pts])
    assert d_astern.max() < 0.15  # only the blockage ahead of the hangar's aft face
    assert d_head.mean() > 5 * d_astern.mean()
    assert astern.deficit((0.0, 0.0, 3.0)) < 0.1 * head_wake.deficit((0.0, 0.0, 3.0))
    assert max(astern.at(*p)[3] for p in pts) == 0.0  # no wake turbulence over the deck


def test_oblique_wind_shifts_the_wake_to_leeward() -> None:
    """Wind from 30° to starboard: the air moves aft and to port, the wake lies to port."""
    green30, red30 = Airwake(V, math.radians(-30.0)), Airwake(V, math.radians(30.0))
    port, stbd = (0.0, 4.0, 3.0), (0.0, -4.0, 3.0)
    assert green30.deficit(port) > 2 * green30.deficit(stbd) + 0.1
    assert red30.deficit(stbd) == pytest.approx(green30.deficit(port))  # mirror image
    strength = [Airwake(V, math.radians(a)).deficit((0.0, 0.0, 3.0)) for a in (0, 30, 60, 90)]
    assert all(a > b for a, b in zip(strength, strength[1:]))  # the pad leaves the wake


def test_turbulence_intensity_over_the_deck() -> None:
    wake = head()
    grid = [
        (x, y, z)
        for x in np.linspace(11, -10, 22)
        for y in (-4, 0, 4)
        for z in np.linspace(0.5, 9, 18)
    ]
    ti = np.array([wake.at(*p)[3] for p in grid])
    assert 0.2 <= ti.max() <= 0.3  # the shear layer
    assert 0.1 <= wake.at(0.0, 0.0, 3.0)[3] <= 0.3  # a hover over the pad
    assert wake.at(-60.0, 0.0, 3.0)[3] < 0.02 and wake.at(0.0, 0.0, 3 * H)[3] < 1e-3


def test_fields_are_continuous() -> None:
    """No jumps a UAV could fly through: the largest change over 5 cm stays small."""
    for angle in (0.0, -25.0, -45.0, 120.0, 180.0):
        wake = Airwake(V, math.radians(angle))
        for line in (
            lambda s: (11.99 - s, 0.0, 3.0),
            lambda s: (0.0, s - 15.0, 3.0),
            lambda s: (2.0, 1.0, s),
        ):
            pts = [line(s) for s in np.arange(0.0, 30.0, 0.05)]
            vals = np.array([wake.at(*p) for p in pts])
            jumps = np.abs(np.diff(vals, axis=0)).max(axis=0)
            assert jumps[0] < 0.05 * V and jumps[1] < 0.05 * V and jumps[3] < 0.05, (angle, jumps)


def test_module_functions_and_scaling() -> None:
    wod = WindOverDeck(10.0, 0.1, 5.0)
    wake = Airwake(wod.speed_mps, wod.direction_rad)
    p = (1.0, 0.5, 2.5)
    assert mean_velocity(p, wod) == wake.at(*p)[:3]
    assert turbulence_intensity(p, wod) == wake.at(*p)[3]
    slow, fast = Airwake(5.0, 0.2).at(*p), Airwake(20.0, 0.2).at(*p)
    assert np.array(fast[:3]) == pytest.approx(4 * np.array(slow[:3]))  # scales with V
    assert fast[3] == pytest.approx(slow[3])  # intensity does not


def test_params_are_checked() -> None:
    with pytest.raises(ValueError, match=r"airwake\.hangar_height_m: must be > 0"):
        AirwakeParams(hangar_height_m=0.0)
    with pytest.raises(ValueError, match=r"airwake\.hangar_aft_x_m: must be < hangar_fwd_x_m"):
        AirwakeParams(hangar_aft_x_m=30.0)
    with pytest.raises(ValueError, match=r"airwake\.spreading_rate"):
        AirwakeParams(spreading_rate=-0.1)
    taller = Airwake(V, 0.0, AirwakeParams(hangar_height_m=9.0))
    assert taller.deficit((0.0, 0.0, 7.0)) > head().deficit((0.0, 0.0, 7.0))


def test_wind_figures_script_runs(tmp_path) -> None:
    """``python -m scripts.studies.wind_figures`` with a tiny budget writes its three figures."""
    import sys
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[2])
    if root not in sys.path:
        sys.path.insert(0, root)
    from scripts.studies import wind_figures

    args = wind_figures.Args(wind_kn=(0.0, 35.0), seconds=1.0, grid_m=3.0, psd_samples=4096)
    args.out_dir = tmp_path
    outs = wind_figures.main(args)
    assert [p.name for p in outs] == ["airwake.png", "gusts.png", "station_keeping.png"]
    assert all(p.stat().st_size > 10_000 for p in outs)
