"""Fickian shifting: direction, free-surface treatment, cap, and what it leaves alone."""

import numpy as np

from solver.free_surface import arc_free_surface
from solver.kernels import QUARTIC
from solver.neighbours import cell_sort, neighbour_list
from solver.particles import BOUNDARY, FLUID
from solver.shifting import shifting_displacements

DX = 0.01
H = 1.3 * DX


def block(nx=20, nz=12, walls=True):
    """Fluid lattice with an open top over three layers of wall particles (bottom, sides)."""
    xs, zs = np.meshgrid((np.arange(nx) + 0.5) * DX, (np.arange(nz) + 0.5) * DX, indexing="ij")
    x, z, kind = [xs.ravel()], [zs.ravel()], [np.full(xs.size, FLUID)]
    if walls:
        for k in range(3):
            bx = (np.arange(-3, nx + 3) + 0.5) * DX
            x.append(bx); z.append(np.full(bx.size, -(k + 0.5) * DX)); kind.append(np.full(bx.size, BOUNDARY))
            bz = (np.arange(nz + 3) + 0.5) * DX
            for side in (-(k + 0.5) * DX, nx * DX + (k + 0.5) * DX):
                x.append(np.full(bz.size, side)); z.append(bz); kind.append(np.full(bz.size, BOUNDARY))
    return np.concatenate(x), np.concatenate(z), np.concatenate(kind).astype(np.int8)


def shifts(x, z, kind, speed=1.0, coefficient=2.0, dt=1e-3, max_shift=0.1 * DX):
    order, cell_start = cell_sort(x, z, 2.2 * H)
    x, z, kind = x[order], z[order], kind[order]
    start, index = neighbour_list(x, z, cell_start, 2.2 * H)
    surface, nx, nz = arc_free_surface(x, z, kind, start, index, H)
    u = np.full(x.shape, speed)
    w = np.zeros_like(x)
    sx, sz = np.zeros_like(x), np.zeros_like(x)
    shifting_displacements(x, z, u, w, np.full(x.shape, DX * DX), kind, surface, nx, nz, start, index, QUARTIC, H, DX, coefficient, dt, max_shift, sx, sz)
    return x, z, kind, surface, nx, nz, sx, sz


def test_regular_lattice_is_not_shifted_in_the_bulk():
    x, z, kind, surface, *_ , sx, sz = shifts(*block())
    bulk = (kind == FLUID) & (x > 4 * DX) & (x < 16 * DX) & (z > 3 * DX) & (z < 8 * DX)
    # grad C vanishes by point symmetry of the lattice; round-off only
    assert np.abs(sx[bulk]).max() < 1e-15 and np.abs(sz[bulk]).max() < 1e-15


def test_a_crowded_particle_is_pushed_back():
    x, z, kind = block()
    target = np.flatnonzero((kind == FLUID) & np.isclose(x, 10.5 * DX) & np.isclose(z, 5.5 * DX))[0]
    x = x.copy()
    x[target] += 0.3 * DX  # towards its right-hand neighbour
    xs, zs, ks, _, _, _, sx, sz = shifts(x, z, kind)
    i = np.flatnonzero(np.isclose(xs, 10.8 * DX) & np.isclose(zs, 5.5 * DX))[0]
    assert sx[i] < 0 and abs(sz[i]) < 1e-3 * abs(sx[i])
    j = np.flatnonzero(np.isclose(xs, 11.5 * DX) & np.isclose(zs, 5.5 * DX))[0]
    assert sx[j] > 0  # and the neighbour it crowds moves away from it


def test_surface_particles_move_only_along_the_surface():
    x, z, kind = block()
    rng = np.random.default_rng(0)
    fluid = kind == FLUID
    x = x + np.where(fluid, rng.uniform(-0.1, 0.1, x.shape) * DX, 0.0)
    z = z + np.where(fluid, rng.uniform(-0.1, 0.1, x.shape) * DX, 0.0)
    xs, zs, ks, surface, nx, nz, sx, sz = shifts(x, z, kind)
    flagged = surface == 1
    assert flagged.sum() >= 18
    assert np.abs(sx[flagged] * nx[flagged] + sz[flagged] * nz[flagged]).max() < 1e-15
    assert np.abs(sx[flagged]).max() > 0  # tangential shifting still happens


def test_cap_boundaries_and_speed_scaling():
    x, z, kind = block()
    x = x + np.where(kind == FLUID, np.random.default_rng(1).uniform(-0.2, 0.2, x.shape) * DX, 0.0)
    *_, ks, _, _, _, sx, sz = shifts(x, z, kind, coefficient=20.0, dt=1.0)
    assert np.hypot(sx, sz).max() <= 0.1 * DX * (1 + 1e-12)
    assert np.all(sx[ks == BOUNDARY] == 0) and np.all(sz[ks == BOUNDARY] == 0)
    *_, sx0, sz0 = shifts(x, z, kind, speed=0.0)
    assert np.all(sx0 == 0) and np.all(sz0 == 0)  # D = A h |u| dt: a particle at rest stays
    *_, sx1, _ = shifts(x, z, kind, speed=1.0)
    *_, sx2, _ = shifts(x, z, kind, speed=2.0)
    small = np.abs(sx1) < 0.04 * DX  # below the cap, the shift is linear in |u|
    np.testing.assert_allclose(sx2[small], 2 * sx1[small], rtol=1e-12, atol=1e-18)
