"""still_water: a closed rectangular tank of water at rest (hydrostatic test).

The tank's walls are three layers of fixed dummy particles; the water starts hydrostatic
(density from the Tait equation) and must stay at rest: pressure rho g |z|, no motion.
"""

from ..config import Field, with_defaults
from .common import Scene, closed_tank_particles, common_schema, probe_layout, require_on_lattice, require_particle_budget, require_resolved, sound_speed

NAME = "still_water"
SUMMARY = "hydrostatic tank: water at rest must stay at rest with p = rho g |z|"

SCHEMA = with_defaults(
    {
        **common_schema(NAME),
        "tank": {
            "length": Field(1.0, "tank length (inner faces of the walls at x = 0 and x = length)", float, gt=0.0, unit="m"),
            "depth": Field(0.5, "water depth d (bottom at z = -d)", float, gt=0.0, unit="m"),
            "height": Field(0.7, "wall height above the bottom", float, gt=0.0, unit="m"),
        },
    },
    {
        "resolution.dx": 0.025,
        "time.end": 2.0,
        "time.probe_interval": 0.02,
        "probes.gauges": [{"name": "centre", "x": 0.5}],
        "probes.pressure": [
            {"name": "p_quarter", "x": 0.5, "z": -0.125},
            {"name": "p_half", "x": 0.5, "z": -0.25},
            {"name": "p_three_quarter", "x": 0.5, "z": -0.375},
        ],
        "probes.velocity": [{"name": "v_half", "x": 0.5, "z": -0.25}],
    },
)


def build(cfg) -> Scene:
    from ..geometry import fill_rectangle

    dx, tank = cfg.resolution.dx, cfg.tank
    require_particle_budget((tank.length + 6 * dx) * tank.height, dx)
    require_resolved("tank.depth", tank.depth, dx, 4, "the water depth")
    require_resolved("tank.length", tank.length, dx, 4, "the tank length")
    require_on_lattice("tank.depth", tank.depth, dx)
    require_on_lattice("tank.length", tank.length, dx)
    if tank.height <= tank.depth:
        from ..config import ConfigError

        raise ConfigError("tank.height", f"must exceed tank.depth = {tank.depth:g} m so the walls hold the water, got {tank.height:g}")
    c0 = sound_speed(cfg, tank.depth)
    fx, fz = fill_rectangle(0.0, tank.length, -tank.depth, 0.0, dx)
    particles = closed_tank_particles(cfg, fx, fz, dx * dx, tank.length, -tank.depth, tank.height - tank.depth, 0.0, c0)
    return Scene(
        name=NAME, config=cfg, particles=particles, dx=dx, h=cfg.resolution.h_over_dx * dx,
        rho0=cfg.fluid.density, gravity=cfg.fluid.gravity, sound_speed=c0, depth_scale=tank.depth,
        bounds=(-3 * dx, tank.length + 3 * dx, -tank.depth - 3 * dx, 4 * tank.height),
        probes=probe_layout(cfg, (0.0, tank.length, -tank.depth, tank.height - tank.depth)),
    )
