"""What linear theory predicts for a particle tank whose free surface acts at its top particle row.

A particle fluid of depth d fills cells of side dx: its top row's centres sit s = dx/2 below the
still-water level, and ISPH imposes the free-surface pressure on that row (the hydrostatic value
rho g s, the Lagrangian pressure of a particle s below a deep-water surface). The half cell above
each top particle has no strain of its own: it moves with its particle. Read that way, the flow is
linear theory for a tank of depth d' = d - s whose surface is the row, and the paddle also pushes
the top half cells' volume, a flux U s at that surface. With the piston's projection on the
propagating mode (``analysis.wavemaker``), the wave height is::

    H / S = 4 sinh^2(k' d') / (sinh 2k'd' + 2k'd') * (1 + k' s coth(k' d')),
    omega^2 = g k' tanh(k' d'),

against 4 sinh^2(kd) / (sinh 2kd + 2kd) with omega^2 = g k tanh(kd) for the continuum. Both
corrections are first order in dx: the height is k' s coth(k' d') high through the second
factor and low through the first, the shallower tank's piston factor, which takes back about
half of that in shallow water (d/dx = 20: -1.29 / -1.38 / -1.48 / -0.78% against +2.64 / +2.86 /
+4.19 / +6.36% at kd = 0.3 / 0.6 / 1.5 / 2.5, together +1.31 / +1.43 / +2.65 / +5.53%); and
the wavenumber is high by the depth change (a phase lag that grows along the tank, largest in
shallow water). Limits (``tests/test_surface_row.py``): shallow
water, H/S -> k' d, so the height ratio -> sqrt(d / d'); deep water, ratio -> 1 + k s.

This is a model of the discretisation, not a correction applied anywhere: the README compares it
with the measured ISPH heights and phases ("ISPH's excess height and the surface row").
"""

from dataclasses import dataclass

import numpy as np

from solver.wave_theory import G, piston_height_to_stroke, wavenumber

from .wavemaker import angular_frequency


@dataclass(frozen=True)
class SurfaceRowPrediction:
    height_error: float  # (H_row - H) / H, the model's wave height against linear theory's
    wavenumber_error: float  # (k' - k) / k
    phase_error_deg_per_wavelength: float  # -360 (k' - k) / k: the phase lag gained per wavelength


def surface_row_prediction(kd: float, depth_over_dx: float, depth: float = 1.0, g: float = G) -> SurfaceRowPrediction:
    """The surface-row model's wave height, wavenumber and phase errors at relative depth kd and d/dx.

    The errors are dimensionless, so ``depth`` only sets the scale (any positive value gives the same
    result up to round-off).
    """
    if not kd > 0.0:
        raise ValueError(f"kd must be > 0, got {kd}")
    if not depth_over_dx > 0.5:
        raise ValueError(f"depth_over_dx must be > 0.5 (the top row's half cell must lie inside the depth), got {depth_over_dx}")
    s = 0.5 * depth / depth_over_dx
    k = kd / depth
    omega = float(angular_frequency(k, depth, g))
    row_depth = depth - s
    k_row = float(wavenumber(omega, row_depth, g))
    height_ratio = piston_height_to_stroke(k_row * row_depth) * (1.0 + k_row * s / np.tanh(k_row * row_depth)) / piston_height_to_stroke(kd)
    k_error = (k_row - k) / k
    return SurfaceRowPrediction(float(height_ratio - 1.0), float(k_error), float(-360.0 * k_error))
