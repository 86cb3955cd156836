"""dam_break, WCSPH: the collapse runs to t sqrt(2g/a) = 3 and records the surge front."""

import math

import numpy as np
import pytest

A, H, G = 0.25, 0.5, 9.81


def test_collapse_to_T3(run_scene):
    t_end = 3.0 * math.sqrt(A / (2 * G))
    ds = run_scene("dam_break", f"time.end={t_end}")
    assert ds.attrs["status"] == "ok"
    assert float(ds.time[-1]) == t_end
    front = ds.front_position.values
    t = ds.time.values
    assert np.isfinite(front).all() and np.isfinite(ds.kinetic_energy.values).all()
    assert ds.front_position.attrs["units"] == "m"
    dx = ds.attrs["dx"]
    # The front starts at the column's edge (last particle centre dx/2 inside it) and advances.
    assert abs(front[0] - (A - dx / 2)) < 1e-9
    assert np.all(np.diff(front) > -0.5 * dx)
    # Ritter's shallow-water dam-break front, a + 2 sqrt(g H) t, bounds any real surge from
    # above (no friction, no vertical acceleration); Martin & Moyce's fronts lie below it.
    assert np.all(front <= A + 2 * math.sqrt(G * H) * t + dx)
    # By T = 3 the front has advanced well beyond the column (Martin & Moyce: Z = x/a ~ 3.5;
    # measured 3.782 at the default dx = 0.0125 m, 3.774 with the plain gradient, 2026-12-23): 2.5 is a third short of that,
    # which a front held back at the column (a wall, a stalled step) would not reach
    assert front[-1] / A > 2.5
    # Potential energy: the column's rho g a H^2 / 2, up to WCSPH's hydrostatic compression of
    # the particle masses (mean gH/c0^2 / 2 = 0.125% at c0 = 20 sqrt(gH); measured +0.083%).
    pe = ds.potential_energy.values
    assert ds.potential_energy.attrs["units"] == "J m-1"
    assert pe[0] == pytest.approx(1000.0 * G * A * H**2 / 2, rel=2e-3)
    # The box does no work: the mechanical energy may only fall. Allowance: the elastic energy of
    # that compression, which the release turns into motion (about 0.1% of what the column can
    # release, rho g a H (H - h_end) / 2 = 245.25 J/m, h_end = a H / L; measured +0.10% at
    # t = 0.01 s); by T = 3 artificial viscosity has taken 8.0% of it (8.8% with the plain gradient).
    released = 1000.0 * G * A * H * (H - A * H / 1.25) / 2
    gain = (ds.kinetic_energy.values + pe - pe[0]) / released
    assert gain.max() < 5e-3 and gain[-1] < 0.0


def test_collapse_with_shifting_stays_in_the_box(run_scene):
    # Shifting with the arc-method surface treatment in a violent flow: no escape, no NaN, and
    # the front still lies between the column edge and Ritter's bound.
    t_end = 3.0 * math.sqrt(A / (2 * G))
    ds = run_scene("dam_break", f"time.end={t_end}", "wcsph.shifting=true", name="shifted.nc")
    assert ds.attrs["status"] == "ok"
    front = ds.front_position.values
    assert np.isfinite(front).all()
    assert np.all(front <= A + 2 * math.sqrt(G * H) * ds.time.values + ds.attrs["dx"])
    assert front[-1] / A > 2.5


def test_only_the_walls_the_column_wets_start_hydrostatic():
    """DBC dummies gain density only from fluid neighbours and never fall below rho0: a dry floor
    built with the column's hydrostatic density (4966-5212 Pa under the default column at dx = 0.02) would
    hold that pressure until the surge arrived. Dry walls start at rho0; the floor under the
    column and the wall behind it at the column's hydrostatic density."""
    from solver.geometry import hydrostatic_density
    from solver.particles import BOUNDARY
    from solver.scenes import build_scene, load_config

    scene = build_scene(load_config("dam_break", ["resolution.dx=0.025"]))
    cfg, p = scene.config, scene.particles
    walls = p.kind == BOUNDARY
    dry = walls & (p.x > cfg.column.width)
    wet = walls & (p.x < cfg.column.width) & (p.z < cfg.column.height)
    assert dry.sum() > 100 and wet.sum() > 50
    assert np.all(p.rho[dry] == cfg.fluid.density)
    np.testing.assert_array_equal(p.rho[wet], hydrostatic_density(p.z[wet], cfg.column.height, cfg.fluid.density, cfg.fluid.gravity, scene.sound_speed))
    assert p.rho[wet].min() > cfg.fluid.density
