"""Measurements at fixed points: wave gauges, pressure and velocity probes.

* Point probes (pressure, velocity) use the Shepard-corrected kernel interpolation over fluid
  particles, f(r) = sum_j V_j f_j W(r - r_j) / sum_j V_j W(r - r_j), which reproduces a constant
  exactly everywhere and a linear field on a regular lattice's interior. Where the free surface
  truncates the support, a field that varies with depth reads biased towards the deeper values:
  hydrostatic pressure reads +64% high half a spacing below the surface, +11% at one spacing,
  exact from 2h (tests/test_probes.py). Wave-tank probe columns stop 2h below the trough.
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

from .kernels import kernel_value
from .particles import FLUID

GAUGE_THRESHOLD = 0.5


@numba.njit(cache=True, inline="always")
def _cell_of(px, pz, xmin, zmin, ncx, ncz, cell_size):
    cx = int(math.floor((px - xmin) / cell_size))
    cz = int(math.floor((pz - zmin) / cell_size))
    return cx, cz


@numba.njit(cache=True)
def _kernel_sums(px, pz, x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h):
    """sum_j V_j W and sum_j V_j W f_j (for each row f of ``values``) over fluid particles."""
    nv = values.shape[0]
    acc = np.zeros(nv)
    s = 0.0
    cx, cz = _cell_of(px, pz, xmin, zmin, ncx, ncz, cell_size)
    support2 = 4.0 * h * h
    for jz in range(max(cz - 1, 0), min(cz + 2, ncz)):
        for jx in range(max(cx - 1, 0), min(cx + 2, ncx)):
            c = jz * ncx + jx
            for j in range(cell_start[c], cell_start[c + 1]):
                if kind[j] != FLUID:
                    continue
                dx = px - x[j]
                dz = pz - z[j]
                r2 = dx * dx + dz * dz
                if r2 >= support2:
                    continue
                wv = volume[j] * kernel_value(kernel, math.sqrt(r2), h)
                s += wv
                for m in range(nv):
                    acc[m] += wv * values[m, j]
    return s, acc


@numba.njit(cache=True, parallel=True)
def interpolate(px, pz, x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h):
    """Shepard-interpolated ``values`` (rows) at points (px, pz); NaN where no fluid is near."""
    n_points = px.shape[0]
    out = np.empty((values.shape[0], n_points))
    for k in numba.prange(n_points):
        s, acc = _kernel_sums(px[k], pz[k], x, z, volume, kind, values, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h)
        for m in range(values.shape[0]):
            out[m, k] = acc[m] / s if s > 0.0 else np.nan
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
            s, _ = _kernel_sums(gx[k], zs, x, z, volume, kind, empty, cell_start, xmin, zmin, ncx, ncz, cell_size, kernel, h)
            if s >= GAUGE_THRESHOLD:
                if m == 0:
                    out[k] = zs
                else:
                    out[k] = zs + spacing * (s - GAUGE_THRESHOLD) / (s - above)
                break
            above = s
    return out
