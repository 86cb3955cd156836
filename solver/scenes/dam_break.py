"""dam_break: a water column collapsing in a box (Martin & Moyce 1952 configuration).

A column of width a and height H rests against the left wall of a box and is released at t = 0.
The surge front position along the floor and the residual column height at the left wall are
recorded; Martin & Moyce scale them by a and time by sqrt(a / (2 g)).
"""

from ..config import ConfigError, Field, with_defaults
from ..geometry import fill_rectangle
from ..particles import FLUID
from .common import Diagnostic, Scene, closed_tank_particles, common_schema, probe_layout, require_on_lattice, require_particle_budget, require_resolved, sound_speed

NAME = "dam_break"
SUMMARY = "water column collapsing in a box; surge front and column height against time"

SCHEMA = with_defaults(
    {
        **common_schema(NAME),
        "column": {
            "width": Field(0.25, "column width a", float, gt=0.0, unit="m"),
            "height": Field(0.5, "column height H", float, gt=0.0, unit="m"),
        },
        "box": {
            "length": Field(1.25, "box length (the column stands at its left wall)", float, gt=0.0, unit="m"),
            "height": Field(1.0, "box wall height (run-up on the far wall after impact exceeds 2 H)", float, gt=0.0, unit="m"),
        },
    },
    {
        "resolution.dx": 0.0125,
        "wcsph.sound_speed_factor": 20.0,
        "fluid.alpha": 0.05,
        "time.end": 0.35,  # t sqrt(2g/a) = 3.1: the surge phase, just before it hits the far wall
        "time.probe_interval": 0.005,
        # no still-water level to take a hydrostatic reference from: the plain symmetric form
        "wcsph.pressure_gradient": "symmetric",
    },
)


def build(cfg) -> Scene:
    dx, col, box = cfg.resolution.dx, cfg.column, cfg.box
    require_particle_budget((box.length + 6 * dx) * box.height, dx)
    require_resolved("column.width", col.width, dx, 4, "the column width")
    require_resolved("column.height", col.height, dx, 4, "the column height")
    for key, value in (("column.width", col.width), ("column.height", col.height), ("box.length", box.length)):
        require_on_lattice(key, value, dx)
    if col.width >= box.length:
        raise ConfigError("column.width", f"must be below box.length = {box.length:g} m, got {col.width:g}")
    if box.height < col.height:
        raise ConfigError("box.height", f"must be at least column.height = {col.height:g} m, got {box.height:g}")
    bottom = 0.0
    c0 = sound_speed(cfg, col.height)
    fx, fz = fill_rectangle(0.0, col.width, bottom, col.height, dx)
    particles = closed_tank_particles(cfg, fx, fz, dx * dx, box.length, bottom, box.height, col.height, c0)
    band = bottom + 2.0 * dx

    def front_position(p):
        near_floor = (p.kind == FLUID) & (p.z < band)
        return float(p.x[near_floor].max()) if near_floor.any() else float("nan")

    def column_height(p):
        near_wall = (p.kind == FLUID) & (p.x < 2.0 * dx)
        return float(p.z[near_wall].max() - bottom + 0.5 * dx) if near_wall.any() else 0.0

    return Scene(
        name=NAME, config=cfg, particles=particles, dx=dx, h=cfg.resolution.h_over_dx * dx,
        rho0=cfg.fluid.density, gravity=cfg.fluid.gravity, sound_speed=c0, depth_scale=col.height,
        bounds=(-3 * dx, box.length + 3 * dx, bottom - 3 * dx, 4 * box.height),
        probes=probe_layout(cfg, (0.0, box.length, bottom, box.height)),
        diagnostics={
            "front_position": Diagnostic("surge front position along the floor (outermost fluid particle centre within 2 dx of the floor)", "m", front_position),
            "column_height": Diagnostic("residual water column height at the left wall (top particle centre + dx/2)", "m", column_height),
        },
    )
