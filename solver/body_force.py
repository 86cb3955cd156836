"""Hydrodynamic force on a rigid group of boundary particles (a forced body), two estimates.

**Pair reaction** (``group_force_x``). The force on dummy particle b is the reaction to the pressure force it exerts on its fluid
neighbours in the symmetric pair form,

    f_b = -sum_i m_b m_i (p_b + p_i) / (rho_b rho_i) grad_b W_bi,

summed over the group. It is the pressure force WCSPH's momentum equation exchanges with the
body, so the body and the fluid conserve momentum together. With ``wcsph.gradient_correction``
(the default since 2026-12-23) the pair term carries (L_i + L_b)/2 r_bi instead of r_bi, L the
renormalisation matrices of the pressure term (identity on the dummies), and so does this sum
(``correction``: the integrator's matrices of the evaluation whose pressure it takes). The viscous exchange (artificial or laminar) is left out either way (the
study's sway runs use no laminar viscosity); for ISPH (whose fluid sees the renormalised
gradient instead) it is the standard dummy-particle estimate of the same surface integral
(for a uniform pressure p on a wall of three layers the continuous form of the double sum gives
p times the wetted length, because the kernel fraction on the fluid side of the face is 1/2).

On the particle lattice the double sum falls short of that by the lattice's kernel-gradient
moment (``solver.kernels.lattice_gradient_moment``, passed in by the caller: 2.25% for the quartic at h = 1.3 dx, 0.6% for
Wendland C2 at 1.7 dx; the hydrostatic thrust on a tank wall measured -2.24% and -0.61% at
d/dx = 12.5 to 50). The force is divided by that moment, which makes it exact for a uniform
pressure on the lattice (measured: thrust within 0.02%). With the correction, a fluid particle
next to the wall has a full support (its dummies count in M), so L_i = I / M there and the pair
carries (1/M + 1)/2 of the plain term: the sum is short by (1 + M)/2 instead, and is divided by
that (``pair_force_moment``; measured: thrust within 0.02% (quartic) and 0.04% (Wendland) at
d/dx = 25, 0.005% and 0.01% at 50, against +1.17% and +0.35% divided by M). Where the free
surface cuts a fluid particle's support below the correction's threshold (det M < 0.6, L = I: the
waterline rows at a body's sides) its pairs carry the plain term, and the divisor makes them
(1 - M)/2 too large (1.1% quartic, 0.3% Wendland): the share of the force those rows carry.

``pressure`` is the pressure the pair term acts on: with WCSPH's hydrostatic split it is p minus
the still-water reference rho0 g q(z). That reference depends on z alone, so its horizontal
resultant on the wetted surface of a section vanishes and the horizontal force is complete;
the vertical force would miss the reference's buoyancy, which is why only the horizontal force
is computed.

Only the group's particles are visited (``members``), in parallel, each writing its own slot.

**Surface pressure** (``surface_force``): F = -sum_k p_k n_k ds_k over quadrature points of the
body's wetted staircase (``solver.geometry.lattice_boundary_faces``, moved with the body), the
pressure extrapolated to each point from the fluid by the wall model's own rule
(``solver.probes.wall_pressures``). It is the definition of the force in potential-flow theory
and what a pressure-sensing body would read, and it needs no pairwise momentum exchange. The
pair reaction samples the pressure over a band about 2h wide on either side of the face: where
the pressure's phase changes across that band (the radiated wave travels about 6 deg per
centimetre at omega' = 1 for the B = 0.2 m section) the pair sum lags the face's pressure. In
ISPH's rectangle sway at T/dx = 5 the two estimates of the same run differ by 13 deg
(README, "Two estimates of the body force"). For WCSPH the pair reaction is the momentum the solver
itself exchanges between body and fluid; for ISPH, whose fluid sees a renormalised gradient with
no pairwise counterpart, the surface pressure is the consistent estimate.
"""

import math

import numba
import numpy as np

from .kernels import kernel_gradient_factor, lattice_gradient_moment
from .particles import FLUID
from .probes import wall_pressures


@numba.njit(cache=True, parallel=True, fastmath={"reassoc", "contract"})
def member_forces_x(members, x, z, pressure, rho, mass, kind, start, index, kernel, h, corrected, lxx, lxz, fx):
    support2 = 4.0 * h * h
    for k in numba.prange(members.shape[0]):
        b = members[k]
        sx = 0.0
        for q in range(start[b], start[b + 1]):
            i = index[q]
            if kind[i] != FLUID:
                continue
            dx = x[b] - x[i]
            dz = z[b] - z[i]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            direction = dx
            if corrected:  # the x row of (L_i + L_b)/2 applied to r_bi, as WCSPH's corrected pair term
                direction = 0.5 * (lxx[i] + lxx[b]) * dx + 0.5 * (lxz[i] + lxz[b]) * dz
            sx -= mass[b] * mass[i] * (pressure[b] + pressure[i]) / (rho[b] * rho[i]) * kernel_gradient_factor(kernel, math.sqrt(r2), h) * direction
        fx[k] = sx


def pair_force_moment(kernel: int, h_over_dx: float, corrected: bool) -> float:
    """What the pair sum of a uniform pressure on the lattice falls short by: the kernel-gradient
    moment M, or with the gradient correction (1 + M)/2 (module docstring)."""
    moment = lattice_gradient_moment(kernel, h_over_dx)
    return 0.5 * (1.0 + moment) if corrected else moment


def group_force_x(particles, group: int, pressure, start, index, kernel: int, h: float, moment: float, correction=None) -> float:
    """Horizontal force in N per metre of span on the boundary particles of ``group``;
    ``moment`` is ``pair_force_moment(...)``, a constant of the scene, and ``correction`` the
    (lxx, lxz) of the renormalisation matrices WCSPH's corrected pressure term uses (None: plain)."""
    p = particles
    members = np.flatnonzero(p.group == group)  # the particle order changes with every cell sort
    fx = np.zeros(members.shape[0])
    lxx, lxz = correction if correction is not None else (np.ones(1), np.zeros(1))
    member_forces_x(members, p.x, p.z, pressure, p.rho, p.mass, p.kind, start, index, kernel, h, correction is not None, lxx, lxz, fx)
    return float(fx.sum()) / moment


def surface_force(surface, displacement, acceleration, particles, rho0: float, gravity: float, grid, h: float) -> tuple[float, float]:
    """(F_x, F_z) in N per metre of span from the pressure on ``surface`` (a ``BodySurface`` in the
    body's rest position) with the body displaced by ``displacement`` and accelerating at
    ``acceleration`` (both (x, z)); ``grid`` is (cell_start, xmin, zmin, ncx, ncz, cell_size)
    of the particles' current cell sort."""
    p = particles
    px = surface.x + displacement[0]
    pz = surface.z + displacement[1]
    pressure = wall_pressures(px, pz, float(acceleration[0]), float(acceleration[1]), rho0, gravity, p.x, p.z, p.mass / p.rho, p.kind, p.p, *grid, h)
    weights = pressure * surface.length
    return -float(np.dot(weights, surface.nx)), -float(np.dot(weights, surface.nz))
