"""Weakly compressible SPH: equation of state, rates of change, symplectic step updates.

Equations (2D, a = destination i, b = source j, r_ij = r_i - r_j, v_ij = v_i - v_j,
grad W_ij = F(r) r_ij with F from ``solver.kernels``):

* Tait equation of state p = B ((rho/rho0)^7 - 1), B = rho0 c0^2 / 7.
* Continuity: drho_i/dt = sum_j m_j v_ij . grad W_ij  + delta-SPH diffusion (fluid-fluid pairs):
  D_i = delta h c0 sum_j V_j 2 (rho_j - rho_i - rho_ij^H) (r_ji . grad W_ij) / r^2,
  with rho_ij^H = rho0 g (z_i - z_j) / c0^2 the hydrostatic part (Fourtakas et al. 2019, linearised;
  the exact form differs by (g dz / c0^2)^2 ~ 1e-4 over a kernel support), or 0 (Molteni &
  Colagrossi 2009). Because r . grad W = r^2 F exactly, the Molteni eta^2 regulariser is not needed.
* Momentum: dv_i/dt = -sum_j m_j (p_i + p_j)/(rho_i rho_j) grad W_ij + viscosity + g, with
  Monaghan artificial viscosity Pi_ij = -alpha c0 mu_ij / rho_bar for approaching pairs,
  mu_ij = h v_ij.r_ij / (r^2 + 0.01 h^2), or the laminar term of Lo & Shao (2002)
  sum_j 4 nu m_j (r_ij . grad W_ij) / ((rho_i + rho_j)(r^2 + 0.01 h^2)) v_ij.
* Dummy boundary particles (dynamic boundary condition of Crespo et al. 2007): their density obeys
  the continuity equation with their fluid neighbours, their pressure the equation of state, their
  motion is prescribed. Their density is never allowed below rho0, so walls never pull on fluid.

Every kernel loops over destination particles with ``prange`` and writes only to index i.
"""

import math

import numba
import numpy as np

from .kernels import kernel_gradient_factor_of_q
from .walls import extrapolation_pair
from .particles import FLUID

VISCOSITY_NONE = 0
VISCOSITY_ARTIFICIAL = 1
VISCOSITY_LAMINAR = 2
VISCOSITY_IDS = {"none": VISCOSITY_NONE, "artificial": VISCOSITY_ARTIFICIAL, "laminar": VISCOSITY_LAMINAR}

DIFFUSION_NONE = 0
DIFFUSION_MOLTENI = 1
DIFFUSION_FOURTAKAS = 2
DIFFUSION_IDS = {"none": DIFFUSION_NONE, "molteni": DIFFUSION_MOLTENI, "fourtakas": DIFFUSION_FOURTAKAS}

GAMMA = 7.0
FASTMATH = {"reassoc", "contract"}


@numba.njit(cache=True, parallel=True)
def equation_of_state(rho, rho0, sound_speed, p):
    b = rho0 * sound_speed * sound_speed / GAMMA
    for i in numba.prange(rho.shape[0]):
        r = rho[i] / rho0
        r2 = r * r
        p[i] = b * (r2 * r2 * r2 * r - 1.0)


@numba.njit(cache=True, inline="always")
def reference_head(z, clearance, depth):
    """q(z) of the reference pressure rho0 g q(z) taken out of the pair term (split form).

    With s = z + clearance: q = 0 above s = 0, q = s^2/(2 depth) for -depth < s < 0, and
    q = -s - depth/2 below (the still-water hydrostatic head, offset by clearance + depth/2). C1,
    so its gradient, added exactly, has no jump. ``clearance`` is the deepest a trough can reach:
    a free-surface particle must never carry a reference, because its truncated kernel sum turns
    p - rho0 g q into a force of order g q / h (a trough below the reference deepens).
    """
    s = z + clearance
    if s >= 0.0:
        return 0.0
    if s > -depth:
        return 0.5 * s * s / depth
    return -s - 0.5 * depth


@numba.njit(cache=True, inline="always")
def reference_head_slope(z, clearance, depth):
    s = z + clearance
    if s >= 0.0:
        return 0.0
    if s > -depth:
        return s / depth
    return -1.0


@numba.njit(cache=True, parallel=True)
def subtract_reference_pressure(z, p, rho0, gravity, clearance, depth, out):
    """out = p - rho0 g q(z): the pressure the split form's pair term acts on (once per particle,
    not once per pair)."""
    for i in numba.prange(z.shape[0]):
        out[i] = p[i] - rho0 * gravity * reference_head(z[i], clearance, depth)


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def rates(
    x, z, u, w, rho, p, mass, kind, start, index,
    kernel, h, sound_speed, rho0, gravity,
    viscosity, alpha, nu, diffusion, delta, boundary_forces, boundary_continuity, split_clearance, split_depth,
    corrected, lxx, lxz, lzz, volume,
    ax, az, drho, mu_max,
):
    """Accelerations (ax, az), density rates drho and max_j |mu_ij| (for the time step).

    ``p`` is the pressure the symmetric pair term acts on: the pressure itself, or with
    ``split_depth > 0`` the pressure minus the reference rho0 g q(z)
    (``subtract_reference_pressure``), whose gradient is then added exactly here.

    Boundary particles get drho from their fluid neighbours when ``boundary_continuity`` (DBC;
    extrapolated walls take their pressure from ``extrapolate_wall_pressure`` instead and skip
    the loop); their ax, az are the fluid forces on them per unit mass when ``boundary_forces``
    (for body forces), otherwise 0.

    ``volume`` holds m / rho of every particle, filled by the caller once per evaluation: with it
    and 1 / rho_i the pair loop has a division only in the viscosity of approaching pairs (a
    division per pair costs about as much as the rest of a pair's arithmetic; measured at 40k
    particles on 2 threads, best of eight calls: 7.7 ms with four divisions per pair, 6.5 ms with
    this).
    """
    n = x.shape[0]
    eta2 = 0.01 * h * h
    support2 = 4.0 * h * h
    diffusion_coeff = 2.0 * delta * h * sound_speed
    hydro_coeff = rho0 * gravity / (sound_speed * sound_speed)
    inv_h = 1.0 / h
    for i in numba.prange(n):
        xi = x[i]
        zi = z[i]
        ui = u[i]
        wi = w[i]
        rhoi = rho[i]
        pi = p[i]
        inv_rhoi = 1.0 / rhoi
        fluid_i = kind[i] == FLUID
        forces_i = fluid_i or boundary_forces
        if not fluid_i and not boundary_forces and not boundary_continuity:
            drho[i] = 0.0
            mu_max[i] = 0.0
            ax[i] = 0.0
            az[i] = 0.0
            continue
        sax = 0.0
        saz = 0.0
        spx = 0.0
        spz = 0.0
        sdr = 0.0
        smu = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            fluid_j = kind[j] == FLUID
            if not fluid_i and not fluid_j:
                continue
            dx = xi - x[j]
            dz = zi - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            f = kernel_gradient_factor_of_q(kernel, math.sqrt(r2) * inv_h, h)
            du = ui - u[j]
            dw = wi - w[j]
            vr = du * dx + dw * dz
            mj = mass[j]
            vj = volume[j]
            rhoj = rho[j]
            sdr += mj * vr * f
            # max |mu| = h |vr| / (r^2 + eta^2), compared by cross-multiplying so that only a new
            # maximum costs a division
            mu_denominator = r2 + eta2
            if h * abs(vr) > smu * mu_denominator:
                smu = h * abs(vr) / mu_denominator
            if fluid_i and fluid_j and diffusion != 0:
                drho_ij = rhoj - rhoi
                if diffusion == 2:
                    drho_ij -= hydro_coeff * dz
                sdr -= diffusion_coeff * drho_ij * f * vj
            if not forces_i:
                continue
            pcoeff = -(pi + p[j]) * vj * inv_rhoi * f
            if corrected:
                mxx = 0.5 * (lxx[i] + lxx[j])
                mxz = 0.5 * (lxz[i] + lxz[j])
                mzz = 0.5 * (lzz[i] + lzz[j])
                spx += pcoeff * (mxx * dx + mxz * dz)
                spz += pcoeff * (mxz * dx + mzz * dz)
            else:
                spx += pcoeff * dx
                spz += pcoeff * dz
            if viscosity == 1:
                if vr < 0.0:
                    coeff = 2.0 * mj * alpha * sound_speed * h * vr / (mu_denominator * (rhoi + rhoj)) * f
                    sax += coeff * dx
                    saz += coeff * dz
            if viscosity == 2:
                lam = 4.0 * nu * mj * r2 * f / ((rhoi + rhoj) * (r2 + eta2))
                sax += lam * du
                saz += lam * dw
        drho[i] = sdr
        mu_max[i] = smu
        sax += spx
        saz += spz
        if fluid_i:
            ax[i] = sax
            az[i] = saz - gravity
            if split_depth > 0.0:
                az[i] -= gravity * rho0 / rhoi * reference_head_slope(zi, split_clearance, split_depth)
        elif boundary_forces:
            ax[i] = sax
            az[i] = saz
        else:
            ax[i] = 0.0
            az[i] = 0.0


@numba.njit(cache=True)
def time_step_limits(ax, az, mu_max, kind, rho, rho0, h, sound_speed, nu):
    """Smallest force, acoustic-viscous and laminar time-step limits (before the CFL factor).

    dt_f = min sqrt(h / |a|), dt_cv = h / (c_max + max |mu|) (Monaghan & Kos 1999, as in
    DualSPHysics), dt_nu = 0.125 h^2 / nu.
    """
    amax2 = 0.0
    mumax = 0.0
    rhomax = rho0
    for i in range(ax.shape[0]):
        if kind[i] == FLUID:
            a2 = ax[i] * ax[i] + az[i] * az[i]
            if a2 > amax2:
                amax2 = a2
            if rho[i] > rhomax:
                rhomax = rho[i]
        if mu_max[i] > mumax:
            mumax = mu_max[i]
    c_max = sound_speed * (rhomax / rho0) ** 3
    dt_force = math.sqrt(h / math.sqrt(amax2)) if amax2 > 0.0 else np.inf
    dt_acoustic = h / (c_max + mumax)
    dt_viscous = 0.125 * h * h / nu if nu > 0.0 else np.inf
    return dt_force, dt_acoustic, dt_viscous


@numba.njit(cache=True, parallel=True)
def predictor(x, z, u, w, rho, ax, az, drho, kind, rho0, half_dt, x_n, z_n, u_n, w_n, rho_n):
    """Save state n, advance fluid to n + 1/2; boundary densities too (clamped at rho0)."""
    for i in numba.prange(x.shape[0]):
        rho_n[i] = rho[i]
        if kind[i] == FLUID:
            x_n[i] = x[i]
            z_n[i] = z[i]
            u_n[i] = u[i]
            w_n[i] = w[i]
            x[i] += half_dt * u[i]
            z[i] += half_dt * w[i]
            u[i] += half_dt * ax[i]
            w[i] += half_dt * az[i]
            rho[i] += half_dt * drho[i]
        else:
            rho[i] = max(rho[i] + half_dt * drho[i], rho0)


@numba.njit(cache=True, parallel=True)
def corrector(x, z, u, w, rho, ax, az, drho, kind, rho0, dt, x_n, z_n, u_n, w_n, rho_n):
    """Symplectic corrector from n to n + 1 with the rates at n + 1/2 (DualSPHysics' form)."""
    for i in numba.prange(x.shape[0]):
        eps = -drho[i] / rho[i] * dt
        rho_new = rho_n[i] * (2.0 - eps) / (2.0 + eps)
        if kind[i] == FLUID:
            un = u_n[i] + dt * ax[i]
            wn = w_n[i] + dt * az[i]
            x[i] = x_n[i] + 0.5 * dt * (un + u_n[i])
            z[i] = z_n[i] + 0.5 * dt * (wn + w_n[i])
            u[i] = un
            w[i] = wn
            rho[i] = rho_new
        else:
            rho[i] = max(rho_new, rho0)


@numba.njit(cache=True)
def max_speed(u, w):
    v2 = 0.0
    for i in range(u.shape[0]):
        s = u[i] * u[i] + w[i] * w[i]
        if s > v2:
            v2 = s
    return math.sqrt(v2)


@numba.njit(cache=True, parallel=True, fastmath=FASTMATH)
def extrapolate_wall_pressure(x, z, rho, p, kind, start, index, kernel, h, rho0, sound_speed, gravity, wall_ax, wall_az):
    """Pressure and density of dummy particles from their fluid neighbours (Adami et al. 2012).

    p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf, with g = (0, -gravity)
    and a_w the wall's own acceleration: the pressure the fluid's momentum equation implies at the
    dummy particle. Clamped at p >= 0 (density >= rho0) so that walls never pull on the fluid, and
    0 where no fluid is near. The density follows from the Tait equation.
    """
    support2 = 4.0 * h * h
    b = rho0 * sound_speed * sound_speed / GAMMA
    for i in numba.prange(x.shape[0]):
        if kind[i] == FLUID:
            continue
        sw = 0.0
        sp = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if kind[j] != FLUID:
                continue
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            wv, hydro = extrapolation_pair(dx, dz, r2, h, rho[j], wall_ax[i], wall_az[i], gravity)
            sw += wv
            sp += wv * (p[j] + hydro)
        pw = sp / sw if sw > 0.0 else 0.0
        if pw < 0.0:
            pw = 0.0
        p[i] = pw
        rho[i] = rho0 * (pw / b + 1.0) ** (1.0 / GAMMA)
