"""Prescribed rigid translation of boundary-particle groups (paddle, forced body).

A motion gives the displacement, velocity and acceleration of its group at time t; every particle
of the group sits at its rest position plus the displacement and moves with the group's velocity.
The acceleration is what the dummy-pressure extrapolation (Adami et al. 2012; ISPH wall rows)
needs: the fluid next to a wall accelerates with it, so the pressure the fluid's momentum equation
implies at a dummy is p_f + rho (g - a_wall) . (r_w - r_f).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class RampedSine:
    """x(t) = r(t) amplitude sin(omega t) along a unit direction, ramped up smoothly.

    r(t) = t/ramp - sin(2 pi t / ramp) / (2 pi) for t < ramp, 1 after: r, r' and r'' are continuous
    at both ends, so the position, velocity and acceleration of the paddle are too, for any ramp
    length (no impulsive pressure at start or at the end of the ramp). With a finite ``stop``
    (>= ramp > 0) the motion ramps down the same way from t = stop, to rest at stop + ramp: a
    wave packet, whose energy can be followed once it has left the paddle.
    """

    amplitude: float  # m (half the stroke)
    omega: float  # rad/s
    ramp: float  # s; 0: no ramp
    direction: tuple[float, float] = (1.0, 0.0)
    stop: float = math.inf  # s; start of the ramp down (inf: never)

    def __post_init__(self):
        if math.isfinite(self.stop) and not (self.ramp > 0.0 and self.stop >= self.ramp):
            raise ValueError(f"a stop needs ramp > 0 and stop >= ramp, got ramp = {self.ramp!r} s, stop = {self.stop!r} s")

    def _ramp(self, t: float) -> tuple[float, float, float]:
        if t >= self.stop:
            r, dr, ddr = self._ramp_up(t - self.stop)
            return 1.0 - r, -dr, -ddr
        return self._ramp_up(t)

    def _ramp_up(self, t: float) -> tuple[float, float, float]:
        if self.ramp <= 0.0 or t >= self.ramp:
            return 1.0, 0.0, 0.0
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        a = 2.0 * math.pi / self.ramp
        return t / self.ramp - math.sin(a * t) / (2.0 * math.pi), (1.0 - math.cos(a * t)) / self.ramp, a * math.sin(a * t) / self.ramp

    def envelope(self, t: float) -> float:
        """r(t): 0 at rest, 1 at full stroke."""
        return self._ramp(t)[0]

    def _scalar(self, t: float) -> tuple[float, float, float]:
        r, dr, ddr = self._ramp(t)
        s, c = math.sin(self.omega * t), math.cos(self.omega * t)
        w, amp = self.omega, self.amplitude
        x = r * amp * s
        v = amp * (dr * s + r * w * c)
        a = amp * (ddr * s + 2.0 * dr * w * c - r * w * w * s)
        return x, v, a

    def _along(self, value: float) -> tuple[float, float]:
        return value * self.direction[0], value * self.direction[1]

    def displacement(self, t: float) -> tuple[float, float]:
        return self._along(self._scalar(t)[0])

    def velocity(self, t: float) -> tuple[float, float]:
        return self._along(self._scalar(t)[1])

    def acceleration(self, t: float) -> tuple[float, float]:
        return self._along(self._scalar(t)[2])


@dataclass(frozen=True)
class PrescribedMotion:
    """Group ``group`` follows ``path`` (anything with displacement/velocity/acceleration(t))."""

    group: int
    path: RampedSine


@numba.njit(cache=True, parallel=True)
def place_group(x, z, u, w, x_rest, z_rest, group, which, dx, dz, ug, wg):
    for i in numba.prange(x.shape[0]):
        if group[i] == which:
            x[i] = x_rest[i] + dx
            z[i] = z_rest[i] + dz
            u[i] = ug
            w[i] = wg


@numba.njit(cache=True, parallel=True)
def set_group_value(a, b, group, which, va, vb):
    for i in numba.prange(a.shape[0]):
        if group[i] == which:
            a[i] = va
            b[i] = vb


def apply_motions(particles, motions, t: float) -> None:
    """Place every moving group at its position and velocity at time t."""
    for m in motions:
        dx, dz = m.path.displacement(t)
        ug, wg = m.path.velocity(t)
        place_group(particles.x, particles.z, particles.u, particles.w, particles.x_rest, particles.z_rest, particles.group, m.group, dx, dz, ug, wg)


def set_velocities(particles, motions, t: float) -> None:
    """Give every moving group its velocity at time t without moving it (ISPH's projection
    imposes the wall velocity at the end of the step on the configuration at its start)."""
    for m in motions:
        ug, wg = m.path.velocity(t)
        set_group_value(particles.u, particles.w, particles.group, m.group, ug, wg)


def set_accelerations(wall_ax: np.ndarray, wall_az: np.ndarray, group: np.ndarray, motions, t: float) -> None:
    """Fill the per-particle wall accelerations at time t: every moving group's, and zero for
    every other particle. The arrays are indexed by the particles' current order, which each
    neighbour-list build permutes, so a slot a moving particle held before a re-sort may now hold
    a fixed wall's dummy (until 2026-12-23 such a dummy kept the moving group's acceleration)."""
    wall_ax.fill(0.0)
    wall_az.fill(0.0)
    for m in motions:
        ax, az = m.path.acceleration(t)
        set_group_value(wall_ax, wall_az, group, m.group, ax, az)
