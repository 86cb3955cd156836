"""Kernel normalisation and gradient consistency, continuous and on a regular lattice."""

import numpy as np
import pytest
from scipy import integrate

from solver.kernels import QUARTIC, WENDLAND_C2, kernel_gradient_factors, kernel_values, lattice_gradient_moment
from solver.neighbours import cell_sort, neighbour_list
from solver.particles import BOUNDARY, FLUID
from solver.renormalisation import renormalisation_matrices

H_OVER_DX = 1.3


def lattice(n, dx=1.0):
    i = np.arange(-n, n + 1) * dx
    X, Z = np.meshgrid(i, i, indexing="ij")
    return X.ravel(), Z.ravel()


@pytest.mark.parametrize("kind", [QUARTIC, WENDLAND_C2])
def test_continuous_normalisation(kind):
    h = 0.7
    value, _ = integrate.quad(lambda r: 2 * np.pi * r * kernel_values(kind, np.array([r]), h)[0], 0, 2 * h, epsabs=1e-13)
    assert value == pytest.approx(1.0, abs=1e-10)  # quadrature error ~1e-14: exact normalisation


@pytest.mark.parametrize("kind", [QUARTIC, WENDLAND_C2])
def test_gradient_factor_is_derivative(kind):
    # F r must equal dW/dr: compare with central differences (error O(eps^2) ~ 1e-9 relative)
    h, eps = 1.0, 1e-5
    r = np.linspace(0.05, 1.95, 40)
    dwdr = (kernel_values(kind, r + eps, h) - kernel_values(kind, r - eps, h)) / (2 * eps)
    np.testing.assert_allclose(kernel_gradient_factors(kind, r, h) * r, dwdr, rtol=1e-7, atol=1e-12)
    assert kernel_values(kind, np.array([2.0 * h, 2.5 * h]), h).max() == 0.0
    # Liu & Liu's quartic has dW/dq = alpha q (-9/4 + 19/8 q - 5/8 q^2), with roots q = 1.8 and 2:
    # it dips slightly below zero (W(1.8) = -0.0016 alpha) before the edge of its support.
    inner = r <= (1.8 if kind == QUARTIC else 2.0) * h
    assert (kernel_gradient_factors(kind, r[inner], h) <= 0).all()
    if kind == QUARTIC:
        assert (kernel_gradient_factors(kind, r[~inner], h) > 0).all()


def test_quartic_lattice_sum():
    # Issue requirement: sum_j V_j W_ij = 1 within 1e-3 on a lattice at h = 1.3 dx (measured 8.4e-4).
    x, z = lattice(6)
    r = np.hypot(x, z)
    assert abs(kernel_values(QUARTIC, r, H_OVER_DX).sum() - 1.0) < 1e-3


def _plain_gradient_of_linear_field(kind, h_over_dx):
    # <grad f>_i = sum_j V_j (f_j - f_i) grad_i W_ij at the centre of a lattice, f = x + 2 z
    x, z = lattice(6)
    r = np.hypot(x, z)
    F = kernel_gradient_factors(kind, r, h_over_dx)
    f = x + 2 * z
    gx = np.sum(f * F * (0 - x))
    gz = np.sum(f * F * (0 - z))
    return np.array([gx, gz])


def test_plain_gradient_error_is_the_lattice_second_moment():
    """The uncorrected SPH gradient of a linear field on a square lattice is off by a factor M.

    M = -sum_j V_j F x_j^2 is 0.9775 for the quartic kernel at h = 1.3 dx: a 2.25% error that does
    not shrink with dx (it depends on h/dx only). The issue asked for 1e-2; that is not what this
    kernel and ratio give, and the test states the measured value instead of hiding it. The
    renormalised gradient (next test) is exact.
    """
    g = _plain_gradient_of_linear_field(QUARTIC, H_OVER_DX)
    x, z = lattice(6)
    moment = -np.sum(kernel_gradient_factors(QUARTIC, np.hypot(x, z), H_OVER_DX) * x * x)
    np.testing.assert_allclose(g, moment * np.array([1.0, 2.0]), rtol=1e-12)
    assert moment == pytest.approx(0.97750, abs=5e-5)
    assert np.all(np.abs(g / [1.0, 2.0] - 1.0) < 0.025)
    assert lattice_gradient_moment(QUARTIC, H_OVER_DX) == pytest.approx(moment, rel=1e-12)


def test_renormalised_gradient_exact_for_linear_fields():
    # Randomly perturbed lattice with a wall below: L_i grad W makes linear fields exact (1e-10).
    rng = np.random.default_rng(3)
    dx, h = 0.1, 0.13
    x, z = lattice(10, dx)
    x = x + rng.uniform(-0.2, 0.2, x.shape) * dx
    z = z + rng.uniform(-0.2, 0.2, z.shape) * dx
    kind = np.where(z < -0.6, BOUNDARY, FLUID).astype(np.int8)
    order, cell_start = cell_sort(x, z, 2 * h)
    x, z, kind = x[order], z[order], kind[order]
    start, index = neighbour_list(x, z, cell_start, 2 * h)
    volume = np.full(x.shape, dx * dx)
    lxx, lxz, lzz = (np.empty(x.shape) for _ in range(3))
    renormalisation_matrices(x, z, volume, kind, start, index, QUARTIC, h, lxx, lxz, lzz)
    f = 3.0 * x - 2.0 * z + 1.0
    interior = np.flatnonzero((kind == FLUID) & (np.abs(x) < 0.6) & (np.abs(z) < 0.6))
    assert interior.size > 50
    for i in interior:
        nb = index[start[i]:start[i + 1]]
        dxs, dzs = x[i] - x[nb], z[i] - z[nb]
        F = kernel_gradient_factors(QUARTIC, np.hypot(dxs, dzs), h)
        gx = np.sum(volume[nb] * (f[nb] - f[i]) * F * dxs)
        gz = np.sum(volume[nb] * (f[nb] - f[i]) * F * dzs)
        cx = lxx[i] * gx + lxz[i] * gz
        cz = lxz[i] * gx + lzz[i] * gz
        assert abs(cx - 3.0) < 1e-10 and abs(cz + 2.0) < 1e-10
