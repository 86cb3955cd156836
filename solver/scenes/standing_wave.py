"""standing_wave: free sloshing of the m-th mode of a closed tank.

The mode has wavenumber k = m pi / L and linear frequency omega^2 = g k tanh(k d); the linear
solution is eta = a cos(kx) cos(omega t). Two ways to start it (``wave.start``):

* ``velocity`` (default): the instant omega t = pi/2, when the surface is flat and all the energy
  is kinetic: particles on the undisturbed lattice, hydrostatic, with the linear velocity field
  u = a omega cosh(k(z+d))/sinh(kd) sin(kx), w = -a omega sinh(k(z+d))/sinh(kd) cos(kx).
  The surface then follows eta = -a cos(kx) sin(omega t).
* ``surface``: the instant t = 0, water at rest under eta = a cos(kx), each column of particles
  stretched to reach eta(x). The columns' unequal spacing is not a discrete equilibrium, and the
  particles' rearrangement adds noise (measured: a large share of the wave energy at a/dx = 2.5).
"""

import math

import numpy as np

from ..config import ConfigError, Field, with_defaults
from .common import Scene, closed_tank_particles, common_schema, probe_layout, require_on_lattice, require_particle_budget, require_resolved, sound_speed

NAME = "standing_wave"
SUMMARY = "sloshing mode of a closed tank from a cosine surface; period against omega^2 = g k tanh(kd)"

SCHEMA = with_defaults(
    {
        **common_schema(NAME),
        "tank": {
            "length": Field(1.0, "tank length L", float, gt=0.0, unit="m"),
            "depth": Field(0.5, "mean water depth d", float, gt=0.0, unit="m"),
            "height": Field(0.8, "wall height above the bottom", float, gt=0.0, unit="m"),
        },
        "wave": {
            "amplitude": Field(0.01, "initial surface amplitude a at the walls", float, gt=0.0, unit="m"),
            "mode": Field(1, "sloshing mode number m (k = m pi / L)", int, ge=1, le=20),
            "start": Field("velocity", "initial state: flat surface with the linear velocity field, or displaced surface at rest", str, choices=("velocity", "surface")),
        },
    },
    {
        "resolution.dx": 0.02,
        "time.end": 4.0,
        "time.probe_interval": 0.01,
        "probes.gauges": [{"name": "quarter", "x": 0.25}, {"name": "three_quarter", "x": 0.75}],
        "probes.velocity": [{"name": "centre_mid_depth", "x": 0.5, "z": -0.25}],
    },
)


def build(cfg) -> Scene:
    from ..geometry import fill_rectangle, fill_under_surface, hydrostatic_density

    dx, tank, wave = cfg.resolution.dx, cfg.tank, cfg.wave
    require_particle_budget((tank.length + 6 * dx) * tank.height, dx)
    require_resolved("tank.depth", tank.depth, dx, 4, "the water depth")
    require_resolved("tank.length", tank.length / wave.mode, dx, 8, "half a wavelength (tank.length / wave.mode)")
    require_on_lattice("tank.depth", tank.depth, dx)
    require_on_lattice("tank.length", tank.length, dx)
    if wave.amplitude >= 0.5 * tank.depth:
        raise ConfigError("wave.amplitude", f"must be below half the depth ({0.5 * tank.depth:g} m) for a small-amplitude sloshing test, got {wave.amplitude:g}")
    if tank.height <= tank.depth + 2 * wave.amplitude:
        raise ConfigError("tank.height", f"must exceed depth + 2 amplitude = {tank.depth + 2 * wave.amplitude:g} m, got {tank.height:g}")
    k = wave.mode * math.pi / tank.length
    c0 = sound_speed(cfg, tank.depth)
    d, a = tank.depth, wave.amplitude
    if wave.start == "surface":
        fx, fz, area = fill_under_surface(0.0, tank.length, -d, lambda x: a * np.cos(k * x), dx)
        surface = a * np.cos(k * fx)
    else:
        fx, fz = fill_rectangle(0.0, tank.length, -d, 0.0, dx)
        area, surface = dx * dx, np.zeros_like(fx)
    particles = closed_tank_particles(cfg, fx, fz, area, tank.length, -d, tank.height - d, 0.0, c0)
    nf = fx.shape[0]
    # Hydrostatic below the local surface, so that the initial state is the linear theory's.
    particles.rho[:nf] = hydrostatic_density(fz, surface, cfg.fluid.density, cfg.fluid.gravity, c0)
    particles.mass[:nf] = particles.rho[:nf] * area
    if wave.start == "velocity":
        omega = linear_frequency(cfg)
        particles.u[:nf] = a * omega * np.cosh(k * (fz + d)) / np.sinh(k * d) * np.sin(k * fx)
        particles.w[:nf] = -a * omega * np.sinh(k * (fz + d)) / np.sinh(k * d) * np.cos(k * fx)
    return Scene(
        name=NAME, config=cfg, particles=particles, dx=dx, h=cfg.resolution.h_over_dx * dx,
        rho0=cfg.fluid.density, gravity=cfg.fluid.gravity, sound_speed=c0, depth_scale=tank.depth,
        bounds=(-3 * dx, tank.length + 3 * dx, -tank.depth - 3 * dx, 4 * tank.height),
        probes=probe_layout(cfg, (0.0, tank.length, -tank.depth, tank.height - tank.depth)),
        trough_depth=a,
    )


def linear_frequency(cfg) -> float:
    """omega of the excited mode from linear theory, omega^2 = g k tanh(k d)."""
    k = cfg.wave.mode * math.pi / cfg.tank.length
    return math.sqrt(cfg.fluid.gravity * k * math.tanh(k * cfg.tank.depth))
