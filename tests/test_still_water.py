"""still_water, WCSPH: a hydrostatic tank must stay at rest with p = rho g |z|.

The default pressure term is the hydrostatic split (wcsph.pressure_gradient) with the kernel
gradient correction (wcsph.gradient_correction, the default since 2026-12-23); the symmetric form
with the plain gradient is measured too, because its bias is the kernel's lattice error (test below).
"""

import numpy as np
import pytest

G, RHO, DEPTH = 9.81, 1000.0, 0.5


def _run(tmp_path_factory, *sets):
    import xarray as xr

    from solver.cli import main

    out = tmp_path_factory.mktemp("still") / "still.nc"
    argv = ["run", "still_water", "-o", str(out), "--no-progress", "--set", "output.snapshot_interval=2.0"]
    for item in sets:
        argv += ["--set", item]
    assert main(argv) == 0
    return xr.load_dataset(out)


@pytest.fixture(scope="module")
def still_water(tmp_path_factory):
    return _run(tmp_path_factory)


@pytest.fixture(scope="module")
def still_water_symmetric(tmp_path_factory):
    return _run(tmp_path_factory, "wcsph.pressure_gradient=symmetric", "wcsph.gradient_correction=false")


def pressure_ratio(ds):
    z = ds.pressure_probe_z.values
    return ds.pressure.isel(time=-1).values / (RHO * G * -z)


def test_tank_stays_at_rest(still_water):
    ds = still_water
    dx = ds.attrs["dx"]
    assert ds.attrs["status"] == "ok" and float(ds.time[-1]) == 2.0
    assert DEPTH / dx >= 20  # the resolution requirement
    kind = ds.particle_kind.values
    last = ds.isel(snapshot=-1)
    x, z = last.particle_x.values[kind == 0], last.particle_z.values[kind == 0]
    # no fluid particle outside the tank (inner wall faces at x = 0, x = L and z = -d)
    assert x.min() > 0 and x.max() < 1.0 and z.min() > -DEPTH
    # every fluid particle's speed below 1% of sqrt(g d) (measured: max 0.35%; 0.2% with the plain gradient)
    speed = np.hypot(last.particle_u.values[kind == 0], last.particle_w.values[kind == 0])
    assert speed.max() < 0.01 * np.sqrt(G * DEPTH)
    assert np.abs(ds.u.values).max() < 0.01 * np.sqrt(G * DEPTH)
    # the surface stays at z = 0 within a tenth of a particle spacing (measured 0.0167 dx at the
    # gauges over the 2 s with the default correction, 0.0037 dx without it, 2026-12-23; 0.1 dx is the gauge's own resolution, dx/4, halved twice)
    assert np.abs(ds.elevation.values).max() < 0.1 * dx


def test_pressure_bias_is_the_kernel_lattice_error(still_water_symmetric):
    """Symmetric form, measured: p / (rho g |z|) = 1.031 to 1.033 at d/dx = 20 (1.034 to 1.035 at d/dx = 40).

    The bias does not shrink with dx. Most of it is the lattice second moment of the quartic kernel
    at h = 1.3 dx, M = 0.9775 (test_kernels): the symmetric SPH pressure gradient of a linear field
    is 2.25% short, so equilibrium on a lattice needs 2.3% more pressure; at h = 1.5 dx (M = 1.021)
    the bias changes sign as M - 1 does (measured -1.6% to -0.3%). The bound is the measured bias with a margin, and the sign is asserted.
    """
    ratio = pressure_ratio(still_water_symmetric)
    assert np.all(ratio > 1.0) and np.all(ratio < 1.04), ratio


def test_pressure_within_two_percent(still_water):
    """Issue #2's 2%, with the default hydrostatic split and gradient correction: measured -0.17%,
    +0.16%, +0.33% at z = -d/4, -d/2, -3d/4 (plain gradient: +0.22%, +0.31%, +0.41%). The hydrostatic part of the gradient is exact there, so the kernel's
    lattice error acts only on the small remainder."""
    ratio = pressure_ratio(still_water)
    assert np.all(np.abs(ratio - 1.0) < 0.02), ratio


def test_extrapolated_walls_reduce_the_bias(tmp_path):
    """Symmetric form, Adami et al. (2012) wall pressure (Wendland weights): measured 1.6%, 1.8%, 2.1% above
    rho g |z| at the probes, against 3.1% to 3.3% with DBC. (With quartic weights it read 1.5% to
    2.0%, but those weights turn negative for q > 1.8 and broke a wall row with one far
    neighbour in ISPH; the issue's 2% is met at two probes of three.)"""
    import xarray as xr

    from solver.cli import main

    out = tmp_path / "still_adami.nc"
    assert main(["run", "still_water", "-o", str(out), "--no-progress", "--set", "wcsph.boundary=extrapolated", "--set", "wcsph.pressure_gradient=symmetric", "--set", "wcsph.gradient_correction=false"]) == 0
    ds = xr.load_dataset(out)
    assert ds.attrs["status"] == "ok"
    ratio = pressure_ratio(ds)
    assert np.all(ratio > 1.0) and np.all(ratio < 1.025), ratio
    assert np.abs(ds.u.values).max() < 0.01 * np.sqrt(G * DEPTH)



def test_density_deviation_series_is_the_hydrostatic_compression(still_water):
    """The recorded largest |rho / rho0 - 1| is the Tait compression at the deepest fluid
    particle, (1 + 7 g (d - dx/2) / c0^2)^(1/7) - 1: the tank is at rest, so nothing else
    compresses it. Measured: +0.7% at the end, +0.8% at most over the run (the deepest row's
    density carries the continuity equation's lattice error at the bottom wall); 2% and 5%."""
    ds = still_water
    dx, c0 = ds.attrs["dx"], ds.attrs["sound_speed"]
    expected = (1.0 + 7.0 * G * (DEPTH - dx / 2) / c0**2) ** (1.0 / 7.0) - 1.0
    series = ds.density_deviation_max.values
    assert ds.density_deviation_max.attrs["units"] == "1"
    assert series[-1] == pytest.approx(expected, rel=0.02)
    assert series.max() < 1.05 * expected  # no start-up transient beyond the compression
