"""2D smoothing kernels with compact support 2h.

Every kernel is exposed as two scalar numba functions of the pair distance r:

* ``kernel_value(kind, r, h)``: W(r, h)
* ``kernel_gradient_factor(kind, r, h)``: F(r, h) such that grad_i W_ij = F * (r_i - r_j).

F = W'(q) / (h r) has a finite limit at r = 0 for both kernels, so pair loops never divide by r and
need no eta regularisation for the kernel itself. F <= 0 on the support, except for the quartic on
1.8 < q < 2, where Liu & Liu's spline dips slightly below zero (W(1.8 h) = -0.0016 alpha_d).

Kernels (``kind`` is one of the module constants):

* QUARTIC (default): Liu & Liu (2003) quartic spline,
  W = 15/(7 pi h^2) (2/3 - 9/8 q^2 + 19/24 q^3 - 5/32 q^4), q = r/h <= 2.
* WENDLAND_C2: W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1), q <= 2.
"""

import math

import numba
import numpy as np

QUARTIC = 0
WENDLAND_C2 = 1

KERNEL_IDS = {"quartic": QUARTIC, "wendland_c2": WENDLAND_C2}

#: support radius in units of h, identical for all kernels here
SUPPORT = 2.0


@numba.njit(cache=True, inline="always")
def kernel_value(kind, r, h):
    q = r / h
    if q >= 2.0:
        return 0.0
    if kind == QUARTIC:
        alpha = 15.0 / (7.0 * math.pi * h * h)
        q2 = q * q
        return alpha * (2.0 / 3.0 - 1.125 * q2 + (19.0 / 24.0) * q2 * q - (5.0 / 32.0) * q2 * q2)
    alpha = 7.0 / (4.0 * math.pi * h * h)
    s = 1.0 - 0.5 * q
    s2 = s * s
    return alpha * s2 * s2 * (2.0 * q + 1.0)


@numba.njit(cache=True, inline="always")
def kernel_gradient_factor(kind, r, h):
    return kernel_gradient_factor_of_q(kind, r / h, h)


@numba.njit(cache=True, inline="always")
def kernel_gradient_factor_of_q(kind, q, h):
    """F at q = r / h: for pair loops that multiply r by a 1 / h computed once, because a division
    per pair costs about as much as the polynomial (numba's inlining does not hoist it)."""
    if q >= 2.0:
        return 0.0
    if kind == QUARTIC:
        alpha = 15.0 / (7.0 * math.pi * h * h * h * h)
        return alpha * (-2.25 + 2.375 * q - 0.625 * q * q)
    alpha = 7.0 / (4.0 * math.pi * h * h * h * h)
    s = 1.0 - 0.5 * q
    return -5.0 * alpha * s * s * s


@numba.njit(cache=True)
def kernel_values(kind, r, h):
    """Vectorised W for arrays of distances (tests, probes)."""
    out = np.empty(r.shape[0])
    for k in range(r.shape[0]):
        out[k] = kernel_value(kind, r[k], h)
    return out


@numba.njit(cache=True)
def kernel_gradient_factors(kind, r, h):
    """Vectorised F for arrays of distances (tests)."""
    out = np.empty(r.shape[0])
    for k in range(r.shape[0]):
        out[k] = kernel_gradient_factor(kind, r[k], h)
    return out


def kernel_id(name: str) -> int:
    try:
        return KERNEL_IDS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; allowed: {', '.join(KERNEL_IDS)}") from None


def lattice_gradient_moment(kind: int, h_over_dx: float) -> float:
    """-sum_j dx^2 F(r_j) x_j^2 over a square lattice of spacing dx (j != 0): the discrete value
    of the kernel-gradient moment whose continuous value is 1 (0.9775 for the quartic at
    h = 1.3 dx, 0.9938 for Wendland C2 at 1.7 dx). A plain SPH gradient of a linear field, and
    the pair force a uniform pressure exerts on a wall, come out short by this factor."""
    reach = int(math.ceil(SUPPORT * h_over_dx))
    offsets = np.arange(-reach, reach + 1, dtype=np.float64)
    x, z = np.meshgrid(offsets, offsets, indexing="ij")
    r = np.hypot(x, z).ravel()
    inside = (r > 0.0) & (r < SUPPORT * h_over_dx)
    return float(-np.sum(kernel_gradient_factors(kind, r[inside], h_over_dx) * x.ravel()[inside] ** 2))
