"""Measurements at fixed points: wave gauges, pressure and velocity probes.

* Point probes (pressure, velocity) fit f(r_j) ~ f0 + g . (r_j - r) to the fluid particles within
  2h by kernel-weighted least squares (weights V_j W(r - r_j)) and read f0 (``linear``, the
  default; moving least squares of order 1): exact for a linear field wherever the support holds
  a non-degenerate cloud of fluid particles, including where a wall or the free surface cuts the
  support. Dummy particles never enter (their values are the wall's, not the fluid's). Where the
  cloud is nearly degenerate (the smallest eigenvalue of its weighted position covariance below
  ``MIN_COVARIANCE_RATIO`` of the largest, e.g. a single row of particles) or its kernel sum is
  below ``MIN_LINEAR_KERNEL_SUM``, the fit falls back to the Shepard mean.
  ``shepard``: the Shepard mean alone, f(r) = sum_j V_j f_j W / sum_j V_j W, exact for a constant
  everywhere and for a linear field only where the support is symmetric; where the surface or a
  wall truncates the support it reads biased towards the values inside: hydrostatic pressure
  reads +64% high half a spacing below the surface, +11% at one spacing (tests/test_probes.py),
  and w one spacing above the bottom +20% high in the d/dx = 40 wave tanks.
* A wave gauge samples the unnormalised kernel sum S(z) = sum_j V_j W(r - r_j) over fluid
  particles on its vertical line at spacing dx/4, scanning from the top down; the surface is the
  first height where S reaches 1/2 (linear interpolation between samples). S is 1 in the bulk and,
  the kernel being symmetric, 1/2 on the edge of a uniformly filled half-plane, so a flat lattice
  whose top particles sit dx/2 below z = 0 reads 0 (within 4e-4 dx). Only fluid particles count,
  so within about 2 dx of a side wall the sum is truncated sideways and the gauge reads low (-0.29
  dx at the first column's centre, -1.6 dx on the wall line): keep gauges 2 dx off walls.
  Splashes separated from the surface by more than the kernel support are seen only if S reaches
  1/2 inside them.

Search: particles are binned in cells of size ``cell_size`` >= 2h + skin, and have moved at most
skin/2 since, so the 3x3 cells around a point hold every particle within 2h of it.
"""

import math

import numba
import numpy as np

from .kernels import WENDLAND_C2, kernel_value
from .particles import FLUID

GAUGE_THRESHOLD = 0.5
#: probe interpolation methods (scene key ``probes.interpolation``) and how the output's long
#: names describe them
INTERPOLATION_NAMES = {"linear": "kernel-weighted linear least-squares fit over fluid particles", "shepard": "Shepard kernel mean over fluid particles"}
INTERPOLATIONS = tuple(INTERPOLATION_NAMES)
#: the linear fit needs a cloud spread in both directions: a single row of particles has
#: covariance ratio 0, a half-plane cut at the probe about 0.3 (quartic, h = 1.3 dx)
MIN_COVARIANCE_RATIO = 0.05
#: and some fluid: below this kernel sum (1 in the bulk, 1/2 on a flat surface) the probe is at
#: the edge of a splash and the Shepard mean is the safer reading
MIN_LINEAR_KERNEL_SUM = 0.1


@numba.njit(cache=True, inline="always")
def _cell_of(px, pz, xmin, zmin, ncx, ncz, cell_size):
    cx = int(math.floor((px - xmin) / cell_size))
    cz = int(math.floor((pz - zmin) / cell_size))
    return cx, cz


@numba.njit(cache=True)
def _weighted_moments(px, pz, x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h):
    """Kernel-weighted moments over the fluid particles within 2h of (px, pz), weights
    V_j W(r - r_j), offsets (xi, zeta) = (r_j - r) / h: sum 1, xi, zeta, xi^2, xi zeta, zeta^2 in
    ``geometry`` and sum f, f xi, f zeta of each row f of ``values`` in ``field``."""
    nv = values.shape[0]
    geometry = np.zeros(6)
    field = np.zeros((3, nv))
    cx, cz = _cell_of(px, pz, xmin, zmin, ncx, ncz, cell_size)
    support2 = 4.0 * h * h
    for jz in range(max(cz - 1, 0), min(cz + 2, ncz)):
        for jx in range(max(cx - 1, 0), min(cx + 2, ncx)):
            c = jz * ncx + jx
            for j in range(cell_start[c], cell_start[c + 1]):
                if kind[j] != FLUID:
                    continue
                dx = x[j] - px
                dz = z[j] - pz
                r2 = dx * dx + dz * dz
                if r2 >= support2:
                    continue
                wv = volume[j] * kernel_value(kernel, math.sqrt(r2), h)
                xi = dx / h  # offsets in units of h keep the moments of order one
                zeta = dz / h
                geometry[0] += wv
                geometry[1] += wv * xi
                geometry[2] += wv * zeta
                geometry[3] += wv * xi * xi
                geometry[4] += wv * xi * zeta
                geometry[5] += wv * zeta * zeta
                for m in range(nv):
                    field[0, m] += wv * values[m, j]
                    field[1, m] += wv * values[m, j] * xi
                    field[2, m] += wv * values[m, j] * zeta
    return geometry, field


@numba.njit(cache=True)
def _point_value(geometry, field, out, k, linear):
    """Shepard mean or weighted least-squares value of each field row into out[:, k]."""
    s = geometry[0]
    if s <= 0.0:
        for m in range(field.shape[1]):
            out[m, k] = np.nan
        return
    cxm = geometry[1] / s  # centroid of the weights, relative to the probe
    czm = geometry[2] / s
    cxx = geometry[3] / s - cxm * cxm
    cxz = geometry[4] / s - cxm * czm
    czz = geometry[5] / s - czm * czm
    half_trace = 0.5 * (cxx + czz)
    spread = math.sqrt(max(0.25 * (cxx - czz) ** 2 + cxz * cxz, 0.0))
    lam_max = half_trace + spread
    lam_min = half_trace - spread
    det = cxx * czz - cxz * cxz
    fit = linear and s >= MIN_LINEAR_KERNEL_SUM and lam_max > 0.0 and lam_min >= MIN_COVARIANCE_RATIO * lam_max
    for m in range(field.shape[1]):
        mean = field[0, m] / s
        if fit:
            cov_x = field[1, m] / s - mean * cxm
            cov_z = field[2, m] / s - mean * czm
            gx = (czz * cov_x - cxz * cov_z) / det
            gz = (cxx * cov_z - cxz * cov_x) / det
            out[m, k] = mean - gx * cxm - gz * czm
        else:
            out[m, k] = mean


@numba.njit(cache=True, parallel=True)
def interpolate(px, pz, x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h, linear):
    """``values`` (rows) at points (px, pz) from the fluid particles: the weighted linear fit
    (``linear`` true) or the Shepard mean; NaN where no fluid is within 2h."""
    n_points = px.shape[0]
    out = np.empty((values.shape[0], n_points))
    for k in numba.prange(n_points):
        geometry, field = _weighted_moments(px[k], pz[k], x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h)
        _point_value(geometry, field, out, k, linear)
    return out


@numba.njit(cache=True, parallel=True)
def wall_pressures(px, pz, wall_ax, wall_az, rho0, gravity, x, z, volume, kind, p, cell_start, xmin, zmin, ncx, ncz, cell_size, h):
    """Pressure at points (px, pz) on the face of a wall moving with acceleration (wall_ax, wall_az),
    extrapolated from the fluid by the dummy particles' rule (``solver.walls.extrapolation_pair``,
    Adami et al. 2012) evaluated through this module's weighted moments: the mean of
    p_f + rho0 (g - a_w) . (r - r_f) with weights V_f W_Wendland, the momentum equation's normal
    pressure gradient at a wall the fluid moves with (the dummies weight by W alone and take
    rho_f for rho0, which differ by the fluid's 0.1-1% compressibility in WCSPH and not at all
    in ISPH). Exact for hydrostatic
    pressure and for the pressure of a rigidly accelerating fluid. Clipped at 0 (the gauge
    pressure of the air: a point above the local free surface extrapolates below it); 0 where no
    fluid is within 2h."""
    n_points = px.shape[0]
    out = np.zeros(n_points)
    values = p.reshape((1, p.shape[0]))
    for k in numba.prange(n_points):
        geometry, field = _weighted_moments(px[k], pz[k], x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, WENDLAND_C2, h)
        s = geometry[0]
        if s <= 0.0:
            continue
        # sum w (r_k - r_f) = -h sum w (xi, zeta)
        value = field[0, 0] / s + rho0 * (wall_ax * h * geometry[1] + (gravity + wall_az) * h * geometry[2]) / s
        out[k] = max(value, 0.0)
    return out


@numba.njit(cache=True, parallel=True)
def gauge_elevations(gx, z_low, z_high, spacing, x, z, volume, kind, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h):
    """Free-surface height on each vertical line x = gx[k] (NaN if no fluid under it)."""
    n_gauges = gx.shape[0]
    out = np.full(n_gauges, np.nan)
    empty = np.zeros((0, x.shape[0]))
    n_samples = int((z_high - z_low) / spacing) + 1
    for k in numba.prange(n_gauges):
        above = 0.0
        for m in range(n_samples):
            zs = z_high - m * spacing
            geometry, _ = _weighted_moments(gx[k], zs, x, z, volume, kind, empty, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h)
            s = geometry[0]
            if s >= GAUGE_THRESHOLD:
                if m == 0:
                    out[k] = zs
                else:
                    out[k] = zs + spacing * (s - GAUGE_THRESHOLD) / (s - above)
                break
            above = s
    return out
