"""Linear water-wave relations the solver needs to set up a wave tank, in plain numpy.

The dispersion relation omega^2 = g k tanh(kd), the group velocity and the piston wavemaker's
Biesel transfer function H/S. They live here, not in ``analysis``, because the solver computes a
paddle stroke from a target wave and the solver never imports the analysis package;
``analysis.wavemaker`` re-exports them with the rest of the theory. Vectorised; SI units.
"""

from __future__ import annotations

import numpy as np

G = 9.81
_NEWTON_MAX_ITER = 50


def _positive(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return arr


def wavenumber(omega, depth, g: float = G):
    """Propagating wavenumber k (rad/m): the positive root of ``omega^2 = g k tanh(k d)``.

    Vectorised over ``omega`` and ``depth`` (broadcast). Starts from the explicit approximation
    of Fenton & McKee (1990, Coastal Eng. 14, 499-513), ``kd = k0d coth((k0d)^(3/4))^(2/3)`` with
    ``k0d = omega^2 d / g`` (error < 1.5 %), then Newton on ``kd tanh(kd) = k0d`` to round-off.
    Accurate for kd from below 1e-3 (shallow) to beyond 1e2 (deep).
    """
    omega = _positive("omega", omega)
    depth = _positive("depth", depth)
    w = omega**2 * depth / g
    y = w / np.tanh(w**0.75) ** (2.0 / 3.0)
    for _ in range(_NEWTON_MAX_ITER):
        th = np.tanh(y)
        # 1 - tanh^2 instead of sech^2 avoids overflow of cosh in deep water.
        dy = (y * th - w) / (th + y * (1.0 - th * th))
        y = y - dy
        if np.all(np.abs(dy) <= 4 * np.finfo(float).eps * y):
            break
    k = y / depth
    return float(k) if k.ndim == 0 else k


def _two_kd_over_sinh(kd):
    # 2kd / sinh(2kd) written with q = exp(-2kd): no overflow in deep water, -> 1 as kd -> 0.
    kd = np.asarray(kd, dtype=float)
    q = np.exp(-2.0 * kd)
    return 4.0 * kd * q / -np.expm1(-4.0 * kd)


def group_velocity(omega, depth, g: float = G):
    """Group velocity cg = (c/2) (1 + 2kd / sinh 2kd) (m/s)."""
    k = wavenumber(omega, depth, g)
    kd = k * np.asarray(depth, dtype=float)
    return 0.5 * np.asarray(omega, dtype=float) / k * (1.0 + _two_kd_over_sinh(kd))


def piston_height_to_stroke(kd):
    """Biesel transfer function ``H/S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd)``.

    Evaluated as ``2 (1 - q)^2 / ((1 - q^2) + 4 kd q)`` with ``q = exp(-2kd)`` (the same expression
    multiplied through by exp(-2kd)), which neither overflows in deep water (-> 2) nor cancels in
    shallow water (-> kd).
    """
    kd = _positive("kd", kd)
    q = np.exp(-2.0 * kd)
    one_minus_q = -np.expm1(-2.0 * kd)
    return 2.0 * one_minus_q**2 / (-np.expm1(-4.0 * kd) + 4.0 * kd * q)


