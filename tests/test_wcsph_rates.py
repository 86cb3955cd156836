"""WCSPH's rates kernel against the equations of ``solver.wcsph``'s docstring, summed over all pairs
in NumPy.

The kernel is written for speed (volumes and 1/rho_i taken out of the pair loop, the viscosity's
maximum compared without dividing, a Verlet list instead of all pairs), so it is checked here
against the plainest statement of the same sums on a disordered state: positions jittered,
velocities and densities random, so every term (continuity, Fourtakas diffusion, pressure,
artificial viscosity of approaching pairs, the time step's max |mu|) is non-zero. The only
difference allowed is round-off: the sums are of O(1e4) Pa terms over about 20 neighbours, so
a relative 1e-10 of each field's largest value is ample and a wrong term (a missing factor, a
stale volume, a swapped index) is off by orders of magnitude more.
"""

import numpy as np
import pytest

from solver.integrators import make_integrator
from solver.kernels import kernel_gradient_factors, kernel_id
from solver.particles import FLUID
from solver.scenes import build_scene, load_config
from solver.wcsph import GAMMA


def disordered_still_water(*overrides, seed=7):
    scene = build_scene(load_config("still_water", ["resolution.dx=0.05", *overrides]))
    integrator = make_integrator(scene)
    p = scene.particles
    rng = np.random.default_rng(seed)
    fluid = p.kind == FLUID
    n_fluid = int(fluid.sum())
    p.x[fluid] += rng.uniform(-0.15, 0.15, n_fluid) * scene.dx
    p.z[fluid] += rng.uniform(-0.15, 0.15, n_fluid) * scene.dx
    p.u[fluid] = rng.normal(0.0, 0.05, n_fluid)
    p.w[fluid] = rng.normal(0.0, 0.05, n_fluid)
    p.rho[:] = scene.rho0 * (1.0 + rng.uniform(-0.01, 0.01, p.n))
    p.rho[~fluid] = np.maximum(p.rho[~fluid], scene.rho0)
    integrator.neighbours.build(p)
    integrator._rates(0.0)
    return scene, integrator


def reference_rates(scene, integrator):
    """ax, az, drho, max |mu| of every fluid particle from the docstring's sums over all pairs."""
    cfg = scene.config
    p = scene.particles
    h, c0, rho0, g = scene.h, integrator.c0, scene.rho0, scene.gravity
    alpha, delta = cfg.fluid.alpha, cfg.wcsph.delta
    assert np.allclose(p.p, rho0 * c0**2 / GAMMA * ((p.rho / rho0) ** GAMMA - 1.0), rtol=1e-12, atol=1e-9)
    fluid = p.kind == FLUID
    # the split form's pair pressure p - rho0 g q(z), q the docstring's reference head, and its
    # slope dq/dz, whose term is added exactly (both zero with the symmetric form)
    q = np.zeros(p.n)
    slope = np.zeros(p.n)
    if cfg.wcsph.pressure_gradient == "hydrostatic_split":
        depth = integrator.split_depth
        s = p.z + integrator.split_clearance
        fade, below = (s < 0.0) & (s > -depth), s <= -depth
        q[fade], slope[fade] = 0.5 * s[fade] ** 2 / depth, s[fade] / depth
        q[below], slope[below] = -s[below] - 0.5 * depth, -1.0
        assert fade.any() and below.any()  # the still water reaches through the fade
    pair_pressure = p.p - rho0 * g * q
    dx = p.x[:, None] - p.x[None, :]
    dz = p.z[:, None] - p.z[None, :]
    r = np.hypot(dx, dz)
    pair = (r < 2.0 * h) & (r > 0.0) & (fluid[:, None] | fluid[None, :])
    f = np.zeros_like(r)
    f[pair] = kernel_gradient_factors(kernel_id(cfg.kernel), r[pair], h)
    du = p.u[:, None] - p.u[None, :]
    dw = p.w[:, None] - p.w[None, :]
    vr = du * dx + dw * dz
    m_j = p.mass[None, :]
    rho_i, rho_j = p.rho[:, None], p.rho[None, :]
    volume_j = m_j / rho_j
    drho = np.sum(m_j * vr * f, axis=1)
    both_fluid = fluid[:, None] & fluid[None, :]
    rho_hydro = rho0 * g * dz / c0**2
    drho -= 2.0 * delta * h * c0 * np.sum(np.where(both_fluid, volume_j * (rho_j - rho_i - rho_hydro) * f, 0.0), axis=1)
    mu = np.where(pair, h * vr / (r**2 + 0.01 * h * h), 0.0)
    pressure_coeff = -m_j * (pair_pressure[:, None] + pair_pressure[None, :]) / (rho_i * rho_j) * f
    if cfg.wcsph.gradient_correction:
        mxx = 0.5 * (integrator.lxx[:, None] + integrator.lxx[None, :])
        mxz = 0.5 * (integrator.lxz[:, None] + integrator.lxz[None, :])
        mzz = 0.5 * (integrator.lzz[:, None] + integrator.lzz[None, :])
        pressure_x, pressure_z = mxx * dx + mxz * dz, mxz * dx + mzz * dz
    else:
        pressure_x, pressure_z = dx, dz
    viscous_coeff = np.where(vr < 0.0, m_j * alpha * c0 * mu / (0.5 * (rho_i + rho_j)) * f, 0.0)
    ax = np.sum(pressure_coeff * pressure_x + viscous_coeff * dx, axis=1)
    az = np.sum(pressure_coeff * pressure_z + viscous_coeff * dz, axis=1) - g
    az -= g * rho0 / p.rho * slope
    return ax[fluid], az[fluid], drho, np.max(np.abs(mu), axis=1)


@pytest.mark.parametrize(
    "overrides",
    [
        ["wcsph.pressure_gradient=symmetric", "wcsph.gradient_correction=false"],
        [],  # the scene default: hydrostatic split, corrected pressure term
    ],
    ids=["plain_symmetric", "default"],
)
def test_rates_equal_the_documented_pair_sums(overrides):
    scene, integrator = disordered_still_water(*overrides)
    p = scene.particles
    fluid = p.kind == FLUID
    ax, az, drho, mu_max = reference_rates(scene, integrator)
    assert np.abs(ax).max() > 0.1 * scene.gravity  # the disorder makes every term count
    for name, got, want in (
        ("ax", integrator.ax[fluid], ax),
        ("az", integrator.az[fluid], az),
        ("drho", integrator.drho, drho),  # walls too: DBC dummies obey continuity
        ("mu_max", integrator.mu_max, mu_max),
    ):
        assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max(), name
