"""Artificial damping layer: relax fluid velocities towards zero at an end of a wave tank.

Over a step dt, fluid particles beyond x_start (x > x_start for a layer at the far end,
``side = +1``; x < x_start at the near end, ``side = -1``) have their velocity multiplied by
exp(-rate(x) dt), rate(x) = max_rate xi^2, xi = min(side (x - x_start) / length, 1). The quadratic
ramp from zero keeps the change of impedance gradual, so the layer absorbs rather than reflects;
the exponential form keeps the factor in (0, 1] for any rate and time step (the linear form
1 - rate dt used by DualSPHysics turns negative if rate dt > 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba

from .particles import FLUID


@numba.njit(cache=True, parallel=True)
def damp_velocities(x, u, w, mass, kind, x_start, length, max_rate, dt, side):
    """Damps in place; returns the change of the fluid's kinetic energy (<= 0)."""
    change = 0.0
    for i in numba.prange(x.shape[0]):
        into = side * (x[i] - x_start)
        if kind[i] != FLUID or into <= 0.0:
            continue
        xi = min(into / length, 1.0)
        factor = math.exp(-max_rate * xi * xi * dt)
        change += 0.5 * mass[i] * (factor * factor - 1.0) * (u[i] * u[i] + w[i] * w[i])
        u[i] *= factor
        w[i] *= factor
    return change


@dataclass(frozen=True)
class DampingLayer:
    x_start: float  # m, where the ramp begins
    length: float  # m, over which the rate ramps up to max_rate
    max_rate: float  # 1/s
    side: int = 1  # +1: the layer lies at x > x_start (far end); -1: at x < x_start (near end)

    def apply(self, particles, dt: float) -> float:
        """Damps the fluid's velocities over dt; returns the kinetic energy change (J/m, <= 0)."""
        return damp_velocities(particles.x, particles.u, particles.w, particles.mass, particles.kind, self.x_start, self.length, self.max_rate, dt, float(self.side))


@dataclass(frozen=True)
class DampingLayers:
    """Several layers (a section radiating to both ends of its tank)."""

    layers: tuple[DampingLayer, ...]

    def apply(self, particles, dt: float) -> float:
        return sum(layer.apply(particles, dt) for layer in self.layers)
