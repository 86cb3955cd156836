"""A rigid-rotation vortex in still water: a fluid keeps rotating, an elastic solid swings back.

This is the diagnosis behind the standing-wave period error (test_standing_wave). A vortex of
angular velocity 2 rad/s and radius 0.15 m is set in the middle of the still_water tank
(dx = 0.02 m). In an inviscid fluid its core keeps rotating (the centrifugal pressure it needs is
45 Pa); measured with WCSPH:
* without the hydrostatic background pressure (g = 0.01 m/s^2, c0 = 100 sqrt(g d)), the core
  angular velocity is still 1.99 rad/s after 0.3 s: the particles behave as a fluid;
* with g = 9.81 m/s^2 (background 2.5 kPa at mid-depth) the rotation reverses within 0.15 s
  (core angular velocity -1.7 rad/s at 0.2 s): the particle lattice has a shear stiffness
  proportional to the background pressure. Fickian shifting (A = 2 or 20) does not remove it.
These two use the symmetric pressure term and the plain gradient (the default before 2026-12-23). With the hydrostatic split (the default for scenes with
a still-water level), most of the background is taken out of the pair term: the core still turns
at 1.80 rad/s after 0.2 s and 1.46 rad/s after 0.3 s, a fluid with some stiffness left. With the
kernel gradient correction of the pressure term on top (``wcsph.gradient_correction``) the core
turns at 2.005 rad/s after 0.3 s: the stiffness is the plain gradient's error on the disordered
lattice, which the correction removes.
"""

import numpy as np
import pytest

from solver.integrators import make_integrator
from solver.particles import FLUID
from solver.scenes import build_scene, load_config

XC, ZC, R, OMEGA = 0.5, -0.25, 0.15, 2.0
PLAIN = ("wcsph.gradient_correction=false",)  # the diagnosis is of the plain pressure gradient


def core_angular_velocity_after(duration, *overrides):
    scene = build_scene(load_config("still_water", ["resolution.dx=0.02", *overrides]))
    p = scene.particles
    fluid = p.kind == FLUID
    r = np.hypot(p.x - XC, p.z - ZC)
    omega = OMEGA * np.clip((R - r) / (0.3 * R), 0.0, 1.0)  # rigid core, linear taper to zero
    p.u[fluid] = (-omega * (p.z - ZC))[fluid]
    p.w[fluid] = (omega * (p.x - XC))[fluid]
    integrator = make_integrator(scene)
    t = 0.0
    while t < duration - 1e-12:
        t += integrator.step(t, duration)
    p = scene.particles
    dxc, dzc = p.x - XC, p.z - ZC
    core = (p.kind == FLUID) & (np.hypot(dxc, dzc) < 0.5 * R)
    return float(np.mean((dxc[core] * p.w[core] - dzc[core] * p.u[core]) / (dxc[core] ** 2 + dzc[core] ** 2)))


def test_vortex_keeps_rotating_without_background_pressure():
    # viscous and acoustic losses over 0.3 s are below 1% (measured 1.993 rad/s)
    assert core_angular_velocity_after(0.3, "fluid.gravity=0.01", "wcsph.sound_speed_factor=100", "wcsph.pressure_gradient=symmetric", *PLAIN) == pytest.approx(OMEGA, rel=0.02)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="lattice shear stiffness under hydrostatic pressure: the core reverses (-1.7 rad/s at 0.2 s)")
def test_vortex_keeps_rotating_under_hydrostatic_pressure():
    turning = core_angular_velocity_after(0.2, "wcsph.pressure_gradient=symmetric", *PLAIN)
    if not -0.5 * OMEGA > turning > -1.5 * OMEGA:  # the documented failure, not any failure (an xfail takes every AssertionError)
        raise ValueError(f"the core turns at {turning!r} rad/s, not the documented reversal (-1.7 rad/s)")
    assert turning == pytest.approx(OMEGA, rel=0.1)


def test_hydrostatic_split_keeps_the_vortex_turning():
    """Measured 1.80 rad/s at 0.2 s (symmetric form: -1.7): a regression guard of the remedy."""
    assert core_angular_velocity_after(0.2, "wcsph.pressure_gradient=hydrostatic_split", *PLAIN) > 1.5


def test_gradient_correction_removes_the_lattice_stiffness():
    """The scene defaults (split form and the pressure term's gradient correction): measured 2.005
    rad/s at 0.3 s (split form alone: 1.46), within the 2% of the g = 0.01 run."""
    assert core_angular_velocity_after(0.3) == pytest.approx(OMEGA, rel=0.02)
