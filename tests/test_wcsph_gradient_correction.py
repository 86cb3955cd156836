"""WCSPH's kernel gradient correction of the pressure term (``wcsph.gradient_correction``).

On the still_water lattice, in hydrostatic equilibrium, the symmetric pressure term of a
particle deeper than the support from every wall and from the free surface is
-(1/rho_i) sum_j V_j (p_i + p_j) grad W_ij. For a pressure linear in z the p_i part sums to zero
(a full, symmetric support) and the p_j part is -(M_zz / rho_i) dp/dz, M_zz the lattice's second
moment of the kernel gradient: the plain term is short by 1 - M_zz, 2.2% for the quartic at
h = 1.3 dx and 0.6% for Wendland C2 at 1.7 dx (``solver.kernels.lattice_gradient_moment``). With
the correction, (L_i + L_j)/2 = M^-1 there and the term is -(1/rho_i) dp/dz to round-off.
"""

import numpy as np
import pytest

from solver.integrators import make_integrator
from solver.kernels import kernel_id, lattice_gradient_moment
from solver.particles import FLUID
from solver.scenes import build_scene, load_config

KERNELS = {"quartic": ["kernel=quartic", "resolution.h_over_dx=1.3"], "wendland_c2": ["kernel=wendland_c2", "resolution.h_over_dx=1.7"]}


def interior_acceleration_error(kernel, *overrides):
    """max |a_z - a_z exact| / g over fluid particles 3 h inside the walls and the surface."""
    scene = build_scene(load_config("still_water", ["resolution.dx=0.02", "wcsph.pressure_gradient=symmetric", *KERNELS[kernel], *overrides]))
    integrator = make_integrator(scene)
    p = scene.particles
    integrator.neighbours.build(p)
    integrator._rates(0.0)
    fluid = p.kind == FLUID
    margin = 3.0 * scene.h  # beyond 2 h the support is full; 3 h also keeps L_j of every neighbour the bulk's
    inner = (
        fluid
        & (p.x > p.x[fluid].min() + margin) & (p.x < p.x[fluid].max() - margin)
        & (p.z > p.z[fluid].min() + margin) & (p.z < p.z[fluid].max() - margin)
    )
    assert inner.sum() > 300
    # p = rho0 g (eta - z) from the initial densities, so -(1/rho) dp/dz - g = g (rho0/rho - 1)
    exact = scene.gravity * (scene.rho0 / p.rho - 1.0)
    return np.abs(integrator.az - exact)[inner].max() / scene.gravity, np.abs(integrator.ax)[inner].max() / scene.gravity, scene


@pytest.mark.parametrize("kernel", KERNELS)
def test_plain_pressure_term_is_short_by_the_lattice_moment(kernel):
    error, _, scene = interior_acceleration_error(kernel, "wcsph.gradient_correction=false")
    moment = lattice_gradient_moment(kernel_id(kernel), scene.h / scene.dx)
    # the measured shortfall is 1 - M_zz to within the 1% density variation over the depth
    # (g d / c0^2), which scales the p_i and p_j parts differently
    assert error == pytest.approx(1.0 - moment, rel=0.02)


@pytest.mark.parametrize("kernel", KERNELS)
def test_corrected_pressure_term_is_exact_for_hydrostatic_pressure(kernel):
    error_z, error_x, _ = interior_acceleration_error(kernel, "wcsph.gradient_correction=true")
    # measured 1e-13: round-off of sums of O(1e4 Pa) terms
    assert error_z < 1e-10
    assert error_x < 1e-10


def test_the_correction_fades_in_over_its_blend_width():
    """With correction_blend_width w > 0, L_i = a M_i^-1 + (1 - a) I, a = (det M_i - d0) / w
    clipped to [0, 1]: the identity below the threshold d0 (the top rows of the still lattice),
    the full inverse from d0 + w on (the bulk), the blend between; with w = 0 the step."""
    from solver.renormalisation import renormalisation_matrices

    scene = build_scene(load_config("still_water", ["resolution.dx=0.02", *KERNELS["wendland_c2"]]))
    integrator = make_integrator(scene)
    p = scene.particles
    integrator.neighbours.build(p)
    nl = integrator.neighbours
    volume = p.mass / p.rho
    n = p.x.size

    def matrices(min_determinant, blend_width):
        out = [np.zeros(n) for _ in range(3)]
        renormalisation_matrices(p.x, p.z, volume, p.kind, nl.start, nl.index, integrator.kernel, scene.h, *out, min_determinant, blend_width)
        return out

    full = matrices(1e-6, 0.0)  # every fluid row corrected: M^-1 itself
    det_m = 1.0 / (full[0] * full[2] - full[1] ** 2)  # det L = 1 / det M
    fluid = p.kind == FLUID
    d0, width = 0.5, 0.3
    weight = np.clip((det_m - d0) / width, 0.0, 1.0)
    blended = matrices(d0, width)
    for got, inverse, identity in zip(blended, full, (1.0, 0.0, 1.0)):
        np.testing.assert_allclose(got[fluid], (weight * inverse + (1.0 - weight) * identity)[fluid], rtol=0, atol=1e-12)
    # the still lattice has rows below, inside and above the blend: the test covers all three
    assert (weight[fluid] == 0.0).any() and ((weight[fluid] > 0.0) & (weight[fluid] < 1.0)).any() and (weight[fluid] == 1.0).any()
    step = matrices(d0, 0.0)
    for got, inverse, identity in zip(step, full, (1.0, 0.0, 1.0)):
        np.testing.assert_allclose(got[fluid], np.where(det_m >= d0, inverse, identity)[fluid], rtol=0, atol=1e-12)


def test_matrices_are_kept_until_a_particle_has_moved_the_refresh_distance():
    """``wcsph.correction_refresh`` r: L is rebuilt when some particle is more than r h from where
    it was at the last build, or the neighbour list was rebuilt (which re-sorts the particles), and
    is then the matrices of the current positions and densities; otherwise it is kept unchanged."""
    from solver.renormalisation import renormalisation_matrices

    refresh = 0.05
    scene = build_scene(load_config("standing_wave", ["resolution.dx=0.05", f"wcsph.correction_refresh={refresh}"]))
    integrator = make_integrator(scene)
    p, nl = scene.particles, integrator.neighbours
    nl.build(p)

    def fresh():
        out = [np.zeros(p.n) for _ in range(3)]
        renormalisation_matrices(p.x, p.z, p.mass / p.rho, p.kind, nl.start, nl.index, integrator.kernel, scene.h, *out, integrator.correction_min_determinant, integrator.correction_blend_width)
        return out

    def assert_in_use(expected):
        for got, want in zip((integrator.lxx, integrator.lxz, integrator.lzz), expected):
            np.testing.assert_array_equal(got, want)

    integrator._rates(0.0)
    assert integrator.correction_builds == 1
    first = fresh()
    assert_in_use(first)
    interior = np.flatnonzero(p.kind == FLUID)[p.n_fluid // 2]
    p.rho[:] *= 1.001  # densities alone do not trigger a rebuild
    p.x[interior] += 0.99 * refresh * scene.h
    integrator._rates(0.0)
    assert integrator.correction_builds == 1
    assert_in_use(first)
    assert not np.array_equal(fresh()[0], first[0])  # the kept L is not today's: the test can tell
    p.x[interior] += 0.02 * refresh * scene.h
    integrator._rates(0.0)
    assert integrator.correction_builds == 2
    assert_in_use(fresh())
    nl.build(p)  # re-sorts: the kept rows would belong to other particles
    integrator._rates(0.0)
    assert integrator.correction_builds == 3
    assert_in_use(fresh())


def test_refresh_zero_rebuilds_the_matrices_at_every_evaluation():
    scene = build_scene(load_config("standing_wave", ["resolution.dx=0.05", "wcsph.correction_refresh=0"]))
    integrator = make_integrator(scene)
    evaluations = []
    evaluate = integrator._rates
    integrator._rates = lambda t: (evaluations.append(t), evaluate(t))
    t = 0.0
    for _ in range(3):
        t += integrator.step(t, 1.0)
    assert len(evaluations) >= 3 * integrator.evaluations_per_step
    assert integrator.correction_builds == len(evaluations)
