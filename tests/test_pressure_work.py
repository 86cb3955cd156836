"""The split of ISPH's pressure work (analysis.pressure_work) against the discrete summation by
parts it rests on.

For the plain operators (L = I) the identity is known in closed form: with
G_i p = sum_j V_j (p_j - p_i) grad_i W_ij and D_i u = sum_j V_j (u_j - u_i) . grad_i W_ij on a
fluid without walls, the pair terms cancel by the antisymmetry of grad W and

    sum_i V_i (u_i . G_i p + p_i D_i u) = -2 sum_i V_i p_i u_i . sum_j V_j grad_i W_ij,

which vanishes wherever the support is full. So the defect is exactly zero for a pressure that
vanishes on the particles whose support the block's edge cuts, and otherwise equals
2 dt sum_i V_i p_i ubar_i . sum_j V_j grad_i W_ij.
"""

import math

import numpy as np
import pytest

from analysis.pressure_work import pressure_work_split
from solver import isph
from solver.kernels import QUARTIC, kernel_gradient_factor
from solver.neighbours import cell_sort, neighbour_list
from solver.particles import BOUNDARY, FLUID
from solver.renormalisation import renormalisation_matrices

RHO, G, DT = 1000.0, 9.81, 0.004


def lattice(columns, rows, dx, walls=False, jitter=0.0, seed=0):
    """A block of fluid (its top row's cell edge at z = 0), optionally on a three-layer floor
    between three-layer side walls, positions jittered by up to ``jitter`` dx."""
    fx, fz = np.meshgrid((np.arange(columns) + 0.5) * dx, -(np.arange(rows) + 0.5) * dx, indexing="ij")
    x, z, kind = [fx.ravel()], [fz.ravel()], [np.full(fx.size, FLUID)]
    if walls:
        for k in range(3):
            bx = (np.arange(-3, columns + 3) + 0.5) * dx
            x.append(bx); z.append(np.full(bx.size, -rows * dx - (k + 0.5) * dx)); kind.append(np.full(bx.size, BOUNDARY))
            for side in (-(k + 0.5) * dx, columns * dx + (k + 0.5) * dx):
                x.append(np.full(rows, side)); z.append(-(np.arange(rows) + 0.5) * dx); kind.append(np.full(rows, BOUNDARY))
    x, z, kind = np.concatenate(x), np.concatenate(z), np.concatenate(kind).astype(np.int8)
    rng = np.random.default_rng(seed)
    fluid = kind == FLUID
    x[fluid] += jitter * dx * rng.uniform(-1, 1, fluid.sum())
    z[fluid] += jitter * dx * rng.uniform(-1, 1, fluid.sum())
    h = 1.3 * dx
    order, cell_start = cell_sort(x, z, 2 * h)
    x, z, kind = x[order], z[order], kind[order]
    start, index = neighbour_list(x, z, cell_start, 2 * h)
    return x, z, kind, start, index, h


def kernel_gradient_sums(x, z, volume, h):
    """sum_j V_j grad_i W_ij over every particle, pair by pair (independent of the solver's loops)."""
    sx, sz = np.zeros(x.size), np.zeros(x.size)
    for i in range(x.size):
        for j in range(x.size):
            r = math.hypot(x[i] - x[j], z[i] - z[j])
            if j != i and r < 2 * h:
                f = volume[j] * kernel_gradient_factor(QUARTIC, r, h)
                sx[i] += f * (x[i] - x[j])
                sz[i] += f * (z[i] - z[j])
    return sx, sz


def projected(x, z, kind, start, index, h, volume, p, gradient_l, seed=1):
    """Random u^n and u*, and u^{n+1} = u* - dt/rho0 G p by the solver's own corrector."""
    rng = np.random.default_rng(seed)
    n = x.size
    u_old, w_old, us, ws = (rng.normal(0.0, 0.05, n) for _ in range(4))
    u, w, ax, az = (np.zeros(n) for _ in range(4))
    isph.correct_velocity(x, z, p, volume, kind, start, index, QUARTIC, h, RHO, DT, *gradient_l, us, ws, u, w, ax, az, u_old, w_old)
    return us, ws, u, w, u_old, w_old


def split(x, z, kind, start, index, h, volume, p, surface, gradient_l, divergence_l, velocities):
    us, ws, u, w, u_old, w_old = velocities
    return pressure_work_split(x, z, RHO * volume, volume, kind, surface, start, index, QUARTIC, h, RHO, G, DT, p, us, ws, u, w, u_old, w_old, gradient_l, divergence_l, 0.0)


def identity_l(n):
    return np.ones(n), np.zeros(n), np.ones(n)


def renormalised_tank(dx):
    """A jittered 8 x 10 block between dummy walls, with the gradient's L (det M down to 0.1) and
    the divergence's (faded in over det M = 0.5-0.8), as the solver runs them."""
    x, z, kind, start, index, h = lattice(8, 10, dx, walls=True, jitter=0.15)
    volume = np.full(x.size, dx * dx)
    gradient_l = identity_l(x.size)
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, *gradient_l)
    divergence_l = identity_l(x.size)
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, *divergence_l, 0.5, 0.3)
    return x, z, kind, start, index, h, volume, gradient_l, divergence_l


def test_plain_operators_sum_by_parts_exactly_where_the_support_is_full():
    dx = 0.1
    x, z, kind, start, index, h = lattice(14, 14, dx)
    volume = np.full(x.size, dx * dx)
    rng = np.random.default_rng(2)
    sx, sz = kernel_gradient_sums(x, z, volume, h)
    # a pressure only where sum_j V_j grad W_ij vanishes (to round-off on the lattice)
    full = np.hypot(sx, sz) < 1e-9 / dx
    p = np.where(full, rng.uniform(0.0, 5e3, x.size), 0.0)
    surface = (z > -dx).astype(np.int8)
    l = identity_l(x.size)
    velocities = projected(x, z, kind, start, index, h, volume, p, l)
    parts = split(x, z, kind, start, index, h, volume, p, surface, l, l, velocities)
    assert full.sum() > 0.25 * x.size
    assert abs(parts["pressure_work"]) > 1e-3
    assert abs(parts["pressure_work_defect"]) < 1e-10 * abs(parts["pressure_work"])


def test_plain_defect_is_the_cut_supports_term_for_any_pressure():
    dx = 0.1
    x, z, kind, start, index, h = lattice(10, 8, dx, jitter=0.1)
    volume = np.full(x.size, dx * dx)
    p = np.random.default_rng(3).uniform(0.0, 5e3, x.size)
    surface = (z > -dx).astype(np.int8)
    l = identity_l(x.size)
    velocities = projected(x, z, kind, start, index, h, volume, p, l)
    parts = split(x, z, kind, start, index, h, volume, p, surface, l, l, velocities)
    sx, sz = kernel_gradient_sums(x, z, volume, h)
    us, ws, u, w, u_old, w_old = velocities
    expected = DT * np.sum(volume * p * ((u + u_old) * sx + (w + w_old) * sz))
    assert abs(expected) > 1e-3 * abs(parts["pressure_work"])
    assert parts["pressure_work_defect"] == pytest.approx(expected, rel=1e-10)
    total = parts["pressure_work_on_divergence"] + parts["pressure_work_on_surface_rows"] + parts["pressure_work_defect"]
    assert total == pytest.approx(parts["pressure_work"], rel=1e-12)
    # with L = I and no dummies the whole defect is the kernel-sum term
    assert parts["pressure_work_defect_kernel_sum"] == pytest.approx(expected, rel=1e-10)
    assert abs(parts["pressure_work_defect_support_variation"]) < 1e-12 * abs(parts["pressure_work"])
    assert parts["pressure_work_defect_wall_velocity"] == 0.0


def test_the_three_pair_sums_add_up_to_the_defect():
    """The defect of the renormalised pair (gradient L down to det M = 0.1, divergence L faded in
    over det M = 0.5-0.8, as the solver runs them) next to moving dummies, for any pressure:
    kernel sum + support variation + wall velocity = defect (the derivation in
    ``defect_pair_sums``), for the step's pressure and for the hydrostatic part."""
    dx = 0.05
    x, z, kind, start, index, h, volume, gradient_l, divergence_l = renormalised_tank(dx)
    p = np.random.default_rng(5).uniform(-500.0, 5e3, x.size)
    us, ws, u, w, u_old, w_old = projected(x, z, kind, start, index, h, volume, p, gradient_l)
    walls = kind != FLUID
    rng = np.random.default_rng(6)
    for velocity in (u, w, u_old, w_old):
        velocity[walls] = rng.normal(0.0, 0.05, walls.sum())
    surface = ((kind == FLUID) & (z > -dx)).astype(np.int8)
    parts = split(x, z, kind, start, index, h, volume, p, surface, gradient_l, divergence_l, (us, ws, u, w, u_old, w_old))
    for name in ("pressure_work_defect", "pressure_work_defect_hydrostatic"):
        pieces = [parts[f"{name}_{suffix}"] for suffix in ("kernel_sum", "support_variation", "wall_velocity")]
        assert all(abs(piece) > 1e-6 * abs(parts[name]) for piece in pieces)
        assert sum(pieces) == pytest.approx(parts[name], rel=1e-10)


def test_renormalised_pair_does_not_sum_by_parts():
    """The projection's operators (renormalised gradient and divergence) leave a defect even for a
    pressure that vanishes where the support is cut: the energy error the split measures."""
    dx = 0.1
    x, z, kind, start, index, h = lattice(14, 14, dx)
    volume = np.full(x.size, dx * dx)
    l = identity_l(x.size)
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, *l)
    sx, sz = kernel_gradient_sums(x, z, volume, h)
    p = np.where(np.hypot(sx, sz) < 1e-9 / dx, np.random.default_rng(2).uniform(0.0, 5e3, x.size), 0.0)
    velocities = projected(x, z, kind, start, index, h, volume, p, l)
    parts = split(x, z, kind, start, index, h, volume, p, (z > -dx).astype(np.int8), l, l, velocities)
    assert abs(parts["pressure_work_defect"]) > 1e-2 * abs(parts["pressure_work"])  # 3.8% here


def test_a_uniform_translation_in_still_water_does_only_the_hydrostatic_work():
    """Fluid and walls moving together at (U, W): the divergence of a uniform field is zero for the
    difference form, renormalised or not, so nothing is done on the divergence or the surface rows,
    and the renormalised gradient of the linear hydrostatic pressure is exactly -rho0 g z-hat: the
    hydrostatic defect is the potential-energy rate dt g W sum m."""
    dx = 0.05
    x, z, kind, start, index, h, volume, gradient_l, divergence_l = renormalised_tank(dx)
    n = x.size
    velocity_u, velocity_w = np.full(n, 0.03), np.full(n, -0.02)
    hydrostatic = RHO * G * (0.0 - z)
    surface = ((kind == FLUID) & (z > -dx)).astype(np.int8)
    parts = pressure_work_split(x, z, RHO * volume, volume, kind, surface, start, index, QUARTIC, h, RHO, G, DT, hydrostatic,
                                velocity_u, velocity_w, velocity_u, velocity_w, velocity_u, velocity_w, gradient_l, divergence_l, 0.0)
    fluid_mass = RHO * volume[kind == FLUID].sum()
    assert abs(parts["pressure_work_on_divergence"]) < 1e-12 * fluid_mass
    assert abs(parts["pressure_work_on_surface_rows"]) < 1e-12 * fluid_mass
    assert parts["pressure_work_defect_hydrostatic"] == pytest.approx(DT * G * -0.02 * fluid_mass, rel=1e-10)
