"""Wave gauges and point probes, Shepard and linear (solver/probes.py), on lattices with known answers.

Units: dx = 0.01 m, h = 1.3 dx (the project's default), quartic kernel, neighbour skin 0.2 h (the
WCSPH default). The probes are called exactly as ``timeloop.Sampler.values`` calls them: gauges
scan from 2h above the top fluid particle down to the bottom of the particle set at dx/4, and the
neighbour grid is the one of a built ``VerletList`` (cell size = its radius 2h + skin).

Tolerances are set from measured errors (quoted in each test) with a margin, and are tight enough
that an error of one gauge sample (dx/4) or a wrong threshold would fail them.
"""

import numpy as np
import pytest

from solver.geometry import box_walls, fill_rectangle, fill_under_surface
from solver.kernels import kernel_id
from solver.neighbours import VerletList
from solver.particles import BOUNDARY, FLUID, FLUID_GROUP, ParticleSet, make_particles
from solver.probes import gauge_elevations, interpolate

DX = 0.01
H = 1.3 * DX
SKIN = 0.2 * H
KERNEL = kernel_id("quartic")
RHO0 = 1000.0
G = 9.81
L, D = 0.4, 0.2  # tank length and depth for the flat lattices


def fluid(x, z, area=DX * DX):
    return make_particles(x, z, area=area, rho=RHO0, kind=FLUID, group=FLUID_GROUP)


def tank(with_walls=True, offset=0.0):
    """Still cell-centred lattice filling [0, L] x [-D, 0] (+ offset in z), optionally with walls."""
    x, z = fill_rectangle(0.0, L, -D, 0.0, DX)
    p = fluid(x, z + offset)
    if with_walls:
        wx, wz = box_walls(0.0, L, -D, 0.05, DX)
        p = ParticleSet.concatenate([p, make_particles(wx, wz + offset, area=DX * DX, rho=RHO0, kind=BOUNDARY, group=0)])
    return p


def built(p):
    nl = VerletList(H, SKIN)
    nl.build(p)  # permutes p by cell
    return nl


def _grid(nl):
    xmin, zmin, ncx, ncz = nl.grid
    return (nl.cell_start, xmin, zmin, ncx, ncz, nl.radius, KERNEL, H)


def gauges(p, nl, gx):
    """As Sampler.values: (gx, z_low, z_high, spacing, x, z, volume, kind, *grid)."""
    top = float(p.z[p.kind == FLUID].max()) + 2.0 * H
    return gauge_elevations(np.asarray(gx, dtype=np.float64), float(p.z.min()), top, 0.25 * DX, p.x, p.z, p.mass / p.rho, p.kind, *_grid(nl))


def interp(p, nl, px, pz, values, linear=False):
    """As Sampler.values: (px, pz, x, z, volume, kind, values[rows, n], *grid, linear) -> [rows, points]."""
    px = np.asarray(px, dtype=np.float64)
    pz = np.asarray(pz, dtype=np.float64)
    return interpolate(px, pz, p.x, p.z, p.mass / p.rho, p.kind, np.atleast_2d(values), *_grid(nl), linear)


# gauge positions: interior (on a column, between columns, arbitrary), and 2 to 2.5 dx from a wall
# (1.5 h to 2 h; closer than that see test_gauge_reads_low_within_a_kernel_width_of_a_wall)
GAUGE_X = np.array([2.0, 2.5, 10.0, 10.5, 20.37, 31.9, 37.5, 38.0]) * DX

# Measured on the flat lattice: |eta| <= 3.8e-4 dx at every x at least 2 dx from a wall (scan of
# 401 positions), the residue of the discrete kernel sum (0.99916 in the bulk instead of 1). One
# gauge sample is dx/4, so 2e-3 dx (5x the measured error) still catches a lost interpolation
# step, a shifted threshold or a half-sample offset.
FLAT_TOL = 2e-3 * DX


def test_flat_lattice_reads_zero_and_ignores_dummies():
    p = tank(with_walls=True)
    eta = gauges(p, built(p), GAUGE_X)
    assert np.all(np.isfinite(eta))
    assert np.max(np.abs(eta)) < FLAT_TOL, eta / DX
    # only FLUID particles enter the kernel sum: the same fluid without its dummy walls (3 layers,
    # well inside 2h of the near-wall gauges) gives bitwise the same readings
    q = tank(with_walls=False)
    assert np.array_equal(gauges(q, built(q), GAUGE_X), eta)


@pytest.mark.parametrize("offset", [0.3 * DX, 0.77 * DX, 12.3 * DX])
def test_still_lattice_shifted_up_reads_the_offset(offset):
    # translation invariance: the gauge samples are anchored to the particles (z_high = top + 2h),
    # so the residue is the flat lattice's (measured identical to 1e-15 dx); same tolerance
    p = tank(with_walls=True, offset=offset)
    eta = gauges(p, built(p), GAUGE_X)
    assert np.max(np.abs(eta - offset)) < FLAT_TOL, (eta - offset) / DX


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="known limitation: within ~1.5 dx of a wall the fluid-only kernel sum is cut off sideways (dummies are not counted), so S reaches 1/2 too low; measured -0.068 dx at dx, -0.29 dx at dx/2, -1.64 dx at the wall line")
def test_gauge_reads_low_within_a_kernel_width_of_a_wall():
    p = tank(with_walls=True)
    eta = gauges(p, built(p), np.array([0.0, 0.5, 1.0, 39.0, 39.5, 40.0]) * DX)
    if not (np.isfinite(eta).all() and -2.0 * DX < eta.min() < -0.05 * DX):  # the documented failure, not any failure
        raise ValueError(f"the gauges near the walls read {eta / DX} dx, not the documented -0.068 to -1.64 dx")
    assert np.max(np.abs(eta)) < FLAT_TOL, eta / DX


def test_sinusoidal_surface():
    # columns stretched under eta = a cos(kx), a = 3 dx, wavelength 40 dx = 31 h, far from the ends
    # of the fluid (x in [10, 70] dx of [0, 80] dx). Measured: max |error| 0.022 dx over 241 gauge
    # positions (rms 0.014 dx): the kernel smooths the curvature, ~ a k^2 h^2. Tolerance 0.05 dx.
    a, k = 3 * DX, 2 * np.pi / (40 * DX)
    x, z, area = fill_under_surface(0.0, 0.8, -D, lambda s: a * np.cos(k * s), DX)
    p = fluid(x, z, area)
    gx = np.linspace(0.1, 0.7, 241)
    err = gauges(p, built(p), gx) - a * np.cos(k * gx)
    assert np.max(np.abs(err)) < 0.05 * DX, np.max(np.abs(err)) / DX


def test_sloping_surface():
    # plane surface eta = 0.1 (x - 0.4): no curvature, so only the lattice residue and the stepped
    # column tops remain. Measured max |error| 1.8e-3 dx over 241 positions; tolerance 0.01 dx.
    slope = 0.1
    x, z, area = fill_under_surface(0.0, 0.8, -D, lambda s: slope * (s - 0.4), DX)
    p = fluid(x, z, area)
    gx = np.linspace(0.1, 0.7, 241)
    err = gauges(p, built(p), gx) - slope * (gx - 0.4)
    assert np.max(np.abs(err)) < 0.01 * DX, np.max(np.abs(err)) / DX


def test_gauge_without_fluid_under_it_is_nan():
    # water column on [0, 0.1] in a tank [0, 0.4] with walls: the bottom dummies run under the dry
    # part and must not count. Fluid edge at x = 0.1, support 2h = 2.6 dx.
    x, z = fill_rectangle(0.0, 0.1, -D, 0.0, DX)
    wx, wz = box_walls(0.0, L, -D, 0.05, DX)
    p = ParticleSet.concatenate([fluid(x, z), make_particles(wx, wz, area=DX * DX, rho=RHO0, kind=BOUNDARY, group=0)])
    gx = np.array([0.05, 0.1 + 3 * DX, 0.3, L + 2 * DX, -3.5 * DX, -1.0, 5.0])  # wet, dry (inside and outside the grid)
    eta = gauges(p, built(p), gx)
    assert abs(eta[0]) < FLAT_TOL
    assert np.all(np.isnan(eta[1:])), eta


# ---------------------------------------------------------------------------------------------
# Shepard point interpolation


@pytest.mark.parametrize("linear", [False, True], ids=["shepard", "linear"])
def test_constant_is_exact_everywhere(linear):
    # Shepard normalisation: exact for a constant wherever any fluid is within 2h, including at
    # walls and the surface; dummy values (set absurd) must not enter. Measured 5.6e-16 relative.
    # The linear fit reproduces a constant too (its gradient is zero to round-off).
    p = tank(with_walls=True)
    nl = built(p)
    v = np.where(p.kind == FLUID, 3.7, 1e6)
    rng = np.random.default_rng(0)
    px, pz = rng.uniform(0.0, L, 300), rng.uniform(-D, 0.0, 300)
    out = interp(p, nl, px, pz, np.vstack((v, -2.0 * v)), linear)
    assert out.shape == (2, 300)
    np.testing.assert_allclose(out[0], 3.7, rtol=1e-12, atol=0)
    np.testing.assert_allclose(out[1], -7.4, rtol=1e-12, atol=0)


def test_linear_field_in_the_interior():
    p = tank(with_walls=True)
    nl = built(p)
    a, b, c = 2.0, 5.0, -7.0
    lin = a + b * p.x + c * p.z
    # (1) at lattice symmetry points (particles, cell corners, edge midpoints) more than 2h from
    # the fluid's edges the weights are symmetric, so the first moment cancels: round-off
    # (measured 2.7e-15 on values of order 1)
    xs = DX * np.r_[np.arange(5, 35), np.arange(5, 35) + 0.5]
    zs = -DX * np.r_[np.arange(5, 15), np.arange(5, 15) + 0.5]
    X, Z = (g.ravel() for g in np.meshgrid(xs, zs))
    np.testing.assert_allclose(interp(p, nl, X, Z, lin)[0], a + b * X + c * Z, rtol=0, atol=1e-12)
    # (2) at arbitrary interior points the lattice leaves a small first moment: measured max error
    # 4.7e-3 |grad p| dx over 400 random points; tolerance 1e-2 |grad p| dx
    rng = np.random.default_rng(1)
    m = 2 * H
    px, pz = rng.uniform(m, L - m, 400), rng.uniform(-D + m, -m, 400)
    err = interp(p, nl, px, pz, lin)[0] - (a + b * px + c * pz)
    assert np.max(np.abs(err)) < 1e-2 * np.hypot(b, c) * DX


def test_hydrostatic_pressure_near_the_surface_is_biased_but_bounded():
    # Shepard is only zeroth-order consistent: near the free surface the weights' centroid lies
    # below the probe, so a field growing with depth reads high. rho g |z| at 1 dx below the surface
    # (top row at dx/2): measured +11.4 % to +11.7 % along the tank; asserted 0 < bias < 15 %.
    # At 3 dx (support clear of the surface, lattice symmetry point) it is exact to round-off
    # (measured 1e-15 relative).
    p = tank(with_walls=True)
    nl = built(p)
    pressure = RHO0 * G * np.maximum(-p.z, 0.0)
    px = np.linspace(0.1, 0.3, 50)
    for depth in (1.0, 3.0):
        ratio = interp(p, nl, px, np.full_like(px, -depth * DX), pressure)[0] / (RHO0 * G * depth * DX) - 1.0
        if depth == 1.0:
            assert np.all((ratio > 0.0) & (ratio < 0.15)), ratio
        else:
            assert np.max(np.abs(ratio)) < 1e-12, ratio


def test_far_from_fluid_is_nan():
    # outside the grid, above the surface by more than 2h (inside the grid: the walls reach
    # z = 0.05), and among wall dummies more than 2h from any fluid particle
    x, z = fill_rectangle(0.0, 0.1, -D, 0.0, DX)
    wx, wz = box_walls(0.0, L, -D, 0.05, DX)
    p = ParticleSet.concatenate([fluid(x, z), make_particles(wx, wz, area=DX * DX, rho=RHO0, kind=BOUNDARY, group=0)])
    nl = built(p)
    px = np.array([10.0, -3.0, 0.05, 0.05, 0.3, 0.3, 0.05])
    pz = np.array([0.0, -0.1, 0.04, 0.5, -D - DX, -0.1, -0.1])
    out = interp(p, nl, px, pz, np.vstack((p.p + 1.0, p.u)))
    assert np.all(np.isnan(out[:, :-1])), out
    assert np.all(np.isfinite(out[:, -1]))  # the last point is in the water: sanity


def test_permutation_invariance():
    # a shuffled particle set is sorted into a different in-cell order, so only the summation order
    # changes: equal to round-off (1e-12 on values of order 1 to 1e3)
    rng = np.random.default_rng(2)
    a, k = 3 * DX, 2 * np.pi / (40 * DX)
    x, z, area = fill_under_surface(0.0, 0.8, -D, lambda s: a * np.cos(k * s), DX)
    wx, wz = box_walls(0.0, 0.8, -D, 0.1, DX)
    base = ParticleSet.concatenate([fluid(x, z, area), make_particles(wx, wz, area=DX * DX, rho=RHO0, kind=BOUNDARY, group=0)])
    base.p[:] = RHO0 * G * (a * np.cos(k * base.x) - base.z) + rng.normal(0, 10.0, base.n)
    base.u[:] = rng.normal(0, 1.0, base.n)
    gx = np.linspace(0.0, 0.8, 33)
    px, pz = rng.uniform(-0.02, 0.82, 200), rng.uniform(-D - 0.02, 0.05, 200)
    results = []
    for shuffle in (False, True):
        p = ParticleSet(**{f: getattr(base, f).copy() for f in base.__dataclass_fields__})
        if shuffle:
            p.permute(rng.permutation(p.n))
        nl = built(p)
        values = np.vstack((p.p, p.u))
        results.append((gauges(p, nl, gx), interp(p, nl, px, pz, values), interp(p, nl, px, pz, values, linear=True)))
    (e0, v0, l0), (e1, v1, l1) = results
    assert np.isfinite(e0).sum() > 20 and np.isfinite(v0).sum() > 200  # mostly wet probes
    np.testing.assert_allclose(e1, e0, rtol=0, atol=1e-12, equal_nan=True)
    np.testing.assert_allclose(v1, v0, rtol=1e-12, atol=1e-12, equal_nan=True)
    np.testing.assert_allclose(l1, l0, rtol=1e-10, atol=1e-10, equal_nan=True)


# ---------------------------------------------------------------------------------------------
# Linear (moving least squares) point interpolation, the default


def test_linear_fit_is_exact_for_a_linear_field_up_to_walls_and_the_surface():
    # The fit's weights reproduce 1, x and z by construction, so a linear field is exact wherever
    # the cloud is not degenerate: at random points over the whole fluid region, including the
    # corners, one spacing from the walls and half a spacing under the surface, where Shepard is
    # biased (asserted alongside, so the test cannot pass on a symmetric support). Measured max
    # error 8e-15 on values of order 5 (Shepard: 0.72 |grad f| dx); tolerance 1e-10.
    p = tank(with_walls=True)
    nl = built(p)
    a, b, c = 2.0, 5.0, -7.0
    lin = a + b * p.x + c * p.z
    rng = np.random.default_rng(3)
    px = np.r_[rng.uniform(0.0, L, 400), np.full(5, 0.5 * DX), np.linspace(0.05, 0.35, 5)]
    pz = np.r_[rng.uniform(-D, 0.0, 400), np.linspace(-D, 0.0, 5), np.full(5, -0.5 * DX)]
    exact = a + b * px + c * pz
    err = interp(p, nl, px, pz, lin, linear=True)[0] - exact
    assert np.max(np.abs(err)) < 1e-10, np.max(np.abs(err))
    shepard_err = interp(p, nl, px, pz, lin)[0] - exact
    assert np.max(np.abs(shepard_err)) > 0.1 * np.hypot(b, c) * DX  # the cut supports are really there


@pytest.mark.parametrize("depth", [0.5, 1.0, 2.0])
def test_linear_fit_reads_hydrostatic_pressure_under_the_surface(depth):
    # rho g |z| under a flat surface (top row at dx/2): Shepard reads +64 % / +11 % high at 0.5 /
    # 1 dx (test above); the fit is exact to round-off (measured 6e-16 relative)
    p = tank(with_walls=True)
    nl = built(p)
    pressure = RHO0 * G * np.maximum(-p.z, 0.0)
    px = np.linspace(0.1, 0.3, 41)
    out = interp(p, nl, px, np.full_like(px, -depth * DX), pressure, linear=True)[0]
    np.testing.assert_allclose(out / (RHO0 * G * depth * DX), 1.0, rtol=0, atol=1e-10)


def test_linear_fit_falls_back_to_shepard_on_a_degenerate_cloud():
    # a single row of fluid particles: no vertical spread, so no vertical gradient can be fitted;
    # the fit must return the Shepard mean (bit for bit) rather than divide by a zero determinant
    x = np.arange(0.5, 40.0) * DX
    p = fluid(x, np.zeros_like(x))
    nl = built(p)
    v = np.sin(p.x / (7 * DX)) + 3.0
    px = np.linspace(0.05, 0.35, 13)
    pz = np.full_like(px, 0.3 * DX)
    lin, shep = interp(p, nl, px, pz, v, linear=True)[0], interp(p, nl, px, pz, v)[0]
    assert np.all(np.isfinite(lin))
    np.testing.assert_array_equal(lin, shep)


def test_linear_fit_error_on_a_curved_field_is_second_order():
    # f = cos(k x) cosh(k (z + D)) (a potential-flow field) sampled half a spacing under the
    # surface: the fit's error is the truncated quadratic term, O((k h)^2) relative; it must fall
    # about fourfold when the wavelength doubles. Measured errors (k = 2 pi / 20 dx and 2 pi /
    # 40 dx, field of order 1) 2.5e-2 and 6.8e-3 (ratio 3.6; Shepard 9.4e-2 and 4.9e-2, first
    # order); asserted ratio 3 to 5, finer error < 1e-2.
    p = tank(with_walls=True)
    nl = built(p)
    errs = []
    for wavelength in (20 * DX, 40 * DX):
        k = 2 * np.pi / wavelength
        f = lambda x, z: np.cos(k * x) * np.cosh(k * (z + D)) / np.cosh(k * D)  # noqa: E731
        px = np.linspace(0.1, 0.3, 41)
        pz = np.full_like(px, -0.5 * DX)
        out = interp(p, nl, px, pz, f(p.x, p.z), linear=True)[0]
        errs.append(np.max(np.abs(out - f(px, pz))))
    assert 3.0 < errs[0] / errs[1] < 5.0, errs
    assert errs[1] < 1e-2, errs
