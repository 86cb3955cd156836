"""The work the pressure does on the fluid in one ISPH projection, split by a discrete summation by
parts of the projection's gradient G and divergence D.

In the continuum, incompressible flow gives -int u . grad p = int p div u - oint p u . n with
div u = 0: the pressure's work is the boundaries' alone (a driven body's; none at a free surface,
where p = 0). The discrete step has the same three parts, and what they are tells where an ISPH
run makes or loses energy. With u* the predicted velocity, u^n and u^{n+1} the velocities before
and after the projection, ubar their mean, V = m / rho0 and sums over fluid particles:

    pressure work = sum m (u^{n+1} - u*) . ubar  =  -dt sum V ubar . G p            (exact)
                  = dt sum_interior V p D(ubar)     "on the divergence": the divergence the
                                                      pressure solve drives to zero and leaves
                  + dt sum_surface V p D(ubar)      "on the surface rows": Dirichlet rows, whose
                                                      divergence is in no equation
                  + defect                          what a summation by parts of G and D leaves.

In the continuum the first two vanish (div u = 0; p = 0 at the surface) and the pressure's work is
the driven body's, W: so the defect less W is an energy error of the spatial operators, which a
smaller time step does not remove, while the work on the divergence the solve leaves is the
step's own (it falls with dt). The renormalised gradient and divergence are not adjoint: even
where the pressure vanishes on every cut support their defect is not zero, where the plain pair's
is (``tests/test_pressure_work.py``). The defect is linear in p; its part for the still-water
hydrostatic pressure rho0 g (z_ref - z) alone is reported too (in the continuum that part is the
surface's, the waves' potential-energy change). Each is also given as three pair sums
(``defect_pair_sums``): the pressure against the kernel sum's zeroth-order error E = sum V grad W
of the particle arrangement, against the variation of the renormalisation across a support, and
against the dummies' velocity. Measured with it: "Where the small sway's energy
comes from" in the README.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from solver import isph
from solver.kernels import kernel_gradient_factor
from solver.particles import FLUID

COLUMNS = {
    "pressure_work": "J m-1",
    "pressure_work_on_divergence": "J m-1",
    "pressure_work_on_surface_rows": "J m-1",
    "pressure_work_defect": "J m-1",
    "pressure_work_defect_kernel_sum": "J m-1",
    "pressure_work_defect_support_variation": "J m-1",
    "pressure_work_defect_wall_velocity": "J m-1",
    "pressure_work_defect_hydrostatic": "J m-1",
    "pressure_work_defect_hydrostatic_kernel_sum": "J m-1",
    "pressure_work_defect_hydrostatic_support_variation": "J m-1",
    "pressure_work_defect_hydrostatic_wall_velocity": "J m-1",
}


@numba.njit(cache=True, parallel=True, fastmath={"reassoc", "contract"})
def defect_pair_sums(x, z, p, volume, kind, start, index, kernel, h, gxx, gxz, gzz, dxx, dxz, dzz, ubar, wbar, dt, kernel_sum, support_variation, wall_velocity):
    """Per particle, the three pair sums whose total is the defect (``pressure_work_split``).

    With G_k p = L^g_k sum_i V_i (p_i - p_k) grad_k W_ki, D_i u = sum_j V_j (u_j - u_i) . L^d_i
    grad_i W_ij on fluid rows, and E_k = sum_i V_i grad_k W_ki:
      kernel_sum_k        = dt V_k p_k ubar_k . (L^g_k + L^d_k) E_k              (fluid k)
      support_variation_k = -dt V_k ubar_k . sum_i V_i p_i (L^g_k - L^d_i) grad_k W_ki
                            (fluid k; a dummy i counts with L^d_i = 0: it has no row of D)
      wall_velocity_k     = -dt V_k ubar_k . sum_(fluid i) V_i p_i L^d_i grad_i W_ik   (dummy k)
    E vanishes on a full regular support; L^g = L^d = I makes the second zero without dummies.
    """
    support2 = 4.0 * h * h
    for k in numba.prange(x.shape[0]):
        fluid_k = kind[k] == FLUID
        ex = 0.0
        ez = 0.0
        vx = 0.0
        vz = 0.0
        for m in range(start[k], start[k + 1]):
            i = index[m]
            rx = x[k] - x[i]
            rz = z[k] - z[i]
            r2 = rx * rx + rz * rz
            if r2 >= support2:
                continue
            f = kernel_gradient_factor(kernel, math.sqrt(r2), h)
            wx = f * rx  # grad_k W_ki
            wz = f * rz
            c = volume[i] * p[i]
            if fluid_k:
                ex += volume[i] * wx
                ez += volume[i] * wz
                axx, axz, azz = gxx[k], gxz[k], gzz[k]
                if kind[i] == FLUID:
                    axx -= dxx[i]
                    axz -= dxz[i]
                    azz -= dzz[i]
                vx += c * (axx * wx + axz * wz)
                vz += c * (axz * wx + azz * wz)
            elif kind[i] == FLUID:
                # grad_i W_ik = -grad_k W_ki
                vx -= c * (dxx[i] * wx + dxz[i] * wz)
                vz -= c * (dxz[i] * wx + dzz[i] * wz)
        if fluid_k:
            sxx, sxz, szz = gxx[k] + dxx[k], gxz[k] + dxz[k], gzz[k] + dzz[k]
            kernel_sum[k] = dt * volume[k] * p[k] * (ubar[k] * (sxx * ex + sxz * ez) + wbar[k] * (sxz * ex + szz * ez))
            support_variation[k] = -dt * volume[k] * (ubar[k] * vx + wbar[k] * vz)
            wall_velocity[k] = 0.0
        else:
            kernel_sum[k] = 0.0
            support_variation[k] = 0.0
            wall_velocity[k] = -dt * volume[k] * (ubar[k] * vx + wbar[k] * vz)


def pressure_work_split(x, z, mass, volume, kind, surface, start, index, kernel, h, rho0, gravity, dt, p, us, ws, u, w, u_old, w_old, gradient_l, divergence_l, reference_level):
    """The split of one projection's pressure work (module docstring), in J per metre of span.

    ``p`` is the step's pressure (fluid and dummies), (us, ws) the predicted velocity, (u, w) the
    corrected one with the walls at the step's end, (u_old, w_old) the start's; ``gradient_l`` and
    ``divergence_l`` the (lxx, lxz, lzz) of the step's gradient and divergence; ``surface`` the
    Dirichlet flags; ``reference_level`` the still-water level of the hydrostatic part.
    """
    fluid = kind == FLUID
    interior = fluid & (surface == 0)
    on_surface = fluid & (surface != 0)
    ubar, wbar = 0.5 * (u + u_old), 0.5 * (w + w_old)
    work = float(np.sum(mass[fluid] * ((u[fluid] - us[fluid]) * ubar[fluid] + (w[fluid] - ws[fluid]) * wbar[fluid])))
    divergence = np.zeros(x.shape[0])
    isph.velocity_divergence(x, z, ubar, wbar, volume, kind, start, index, kernel, h, *divergence_l, divergence)
    weighted = dt * volume * divergence
    on_divergence = float(np.sum(weighted[interior] * p[interior]))
    on_surface_rows = float(np.sum(weighted[on_surface] * p[on_surface]))
    hydrostatic = rho0 * gravity * (reference_level - z)
    # the corrector's own gradient, as the PPE assembles it: -dt sum V ubar . G p_h
    gx, gz = isph.gradient_operator(x, z, volume, kind, start, index, kernel, h, *gradient_l)
    hydrostatic_work = float(-dt * np.sum(mass[fluid] / rho0 * ((gx @ hydrostatic)[fluid] * ubar[fluid] + (gz @ hydrostatic)[fluid] * wbar[fluid])))
    hydrostatic_rows = float(np.sum(weighted[fluid] * hydrostatic[fluid]))
    parts = {
        "pressure_work": work,
        "pressure_work_on_divergence": on_divergence,
        "pressure_work_on_surface_rows": on_surface_rows,
        "pressure_work_defect": work - on_divergence - on_surface_rows,
        "pressure_work_defect_hydrostatic": hydrostatic_work - hydrostatic_rows,
    }
    sums = np.zeros(x.shape[0]), np.zeros(x.shape[0]), np.zeros(x.shape[0])
    for name, pressure in (("pressure_work_defect", p), ("pressure_work_defect_hydrostatic", hydrostatic)):
        defect_pair_sums(x, z, pressure, volume, kind, start, index, kernel, h, *gradient_l, *divergence_l, ubar, wbar, dt, *sums)
        for suffix, values in zip(("kernel_sum", "support_variation", "wall_velocity"), sums):
            parts[f"{name}_{suffix}"] = float(values.sum())
    return {name: parts[name] for name in COLUMNS}
