"""Hydrodynamic force on a rigid group of boundary particles (a forced body).

The force on dummy particle b is the reaction to the pressure force it exerts on its fluid
neighbours in the symmetric pair form,

    f_b = -sum_i m_b m_i (p_b + p_i) / (rho_b rho_i) grad_b W_bi,

summed over the group. It is the force WCSPH's momentum equation exchanges with the body, so the
body and the fluid conserve momentum together; for ISPH (whose fluid sees the renormalised
gradient instead) it is the standard dummy-particle estimate of the same surface integral
(for a uniform pressure p on a wall of three layers the continuous form of the double sum gives
p times the wetted length, because the kernel fraction on the fluid side of the face is 1/2).

On the particle lattice the double sum falls short of that by the lattice's kernel-gradient
moment (``solver.kernels.lattice_gradient_moment``, passed in by the caller: 2.25% for the quartic at h = 1.3 dx, 0.6% for
Wendland C2 at 1.7 dx; the hydrostatic thrust on a tank wall measured -2.24% and -0.61% at
d/dx = 12.5 to 50). The force is divided by that moment, which makes it exact for a uniform
pressure on the lattice (measured: thrust within 0.02%).

``pressure`` is the pressure the pair term acts on: with WCSPH's hydrostatic split it is p minus
the still-water reference rho0 g q(z). That reference depends on z alone, so its horizontal
resultant on the wetted surface of a section vanishes and the horizontal force is complete;
the vertical force would miss the reference's buoyancy, which is why only the horizontal force
is computed.

Only the group's particles are visited (``members``), in parallel, each writing its own slot.
"""

import math

import numba
import numpy as np

from .kernels import kernel_gradient_factor
from .particles import FLUID


@numba.njit(cache=True, parallel=True, fastmath={"reassoc", "contract"})
def member_forces_x(members, x, z, pressure, rho, mass, kind, start, index, kernel, h, fx):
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
            sx -= mass[b] * mass[i] * (pressure[b] + pressure[i]) / (rho[b] * rho[i]) * kernel_gradient_factor(kernel, math.sqrt(r2), h) * dx
        fx[k] = sx


def group_force_x(particles, group: int, pressure, start, index, kernel: int, h: float, moment: float) -> float:
    """Horizontal force in N per metre of span on the boundary particles of ``group``;
    ``moment`` is ``lattice_gradient_moment(kernel, h / dx)``, a constant of the scene."""
    p = particles
    members = np.flatnonzero(p.group == group)  # the particle order changes with every cell sort
    fx = np.zeros(members.shape[0])
    member_forces_x(members, p.x, p.z, pressure, p.rho, p.mass, p.kind, start, index, kernel, h, fx)
    return float(fx.sum()) / moment
