"""Kernel-gradient renormalisation (Bonet & Lok 1999; Randles & Libersky 1996).

L_i = [sum_j V_j (r_j - r_i) (x) grad_i W_ij]^-1, so that the corrected gradient
L_i grad_i W_ij differentiates linear fields exactly on any particle arrangement with a full
enough support. With grad_i W_ij = F r_ij, the matrix is M_i = -sum_j V_j F r_ij r_ij^T
(symmetric, positive definite in the bulk). Where the support is badly truncated (an isolated
or splash particle) M_i is near singular; there the correction is skipped (L = I) rather than
amplifying noise: the threshold is det M_i < ``min_determinant`` (det M = 1 in a full support;
ISPH uses ``MIN_DETERMINANT``). With ``blend_width`` > 0 the correction fades in instead of
switching on: L = w L + (1 - w) I with w rising linearly from 0 at ``min_determinant`` to 1 at
``min_determinant + blend_width``, so that a particle whose det M wanders across the threshold
(as the support near a moving free surface changes) does not see its force jump.
"""

import math

import numba
from .kernels import kernel_gradient_factor
from .particles import FLUID

MIN_DETERMINANT = 0.1


@numba.njit(cache=True, parallel=True, fastmath={"reassoc", "contract"})
def renormalisation_matrices(x, z, volume, kind, start, index, kernel, h, lxx, lxz, lzz, min_determinant=MIN_DETERMINANT, blend_width=0.0):
    """Symmetric 2x2 L_i of fluid particles (identity for boundary particles)."""
    support2 = 4.0 * h * h
    for i in numba.prange(x.shape[0]):
        if kind[i] != FLUID:
            lxx[i] = 1.0
            lxz[i] = 0.0
            lzz[i] = 1.0
            continue
        mxx = 0.0
        mxz = 0.0
        mzz = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = x[i] - x[j]
            dz = z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= support2:
                continue
            c = -volume[j] * kernel_gradient_factor(kernel, math.sqrt(r2), h)
            mxx += c * dx * dx
            mxz += c * dx * dz
            mzz += c * dz * dz
        det = mxx * mzz - mxz * mxz
        if det < min_determinant:
            lxx[i] = 1.0
            lxz[i] = 0.0
            lzz[i] = 1.0
        else:
            weight = 1.0
            if blend_width > 0.0:
                weight = min(1.0, (det - min_determinant) / blend_width)
            lxx[i] = weight * mzz / det + (1.0 - weight)
            lxz[i] = -weight * mxz / det
            lzz[i] = weight * mxx / det + (1.0 - weight)

