"""What every scene shares: the common part of the schema and the runtime ``Scene`` description.

A scene builder turns a validated configuration into a ``Scene``: the particles, the probes and
the optional parts it needs (moving objects, damping layer, free-surface detection, diagnostics).
The time loop runs only what the ``Scene`` names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..config import REQUIRED, ConfigError, Field, Section
from ..geometry import box_walls, hydrostatic_density, lattice_count
from ..kernels import KERNEL_IDS
from ..particles import BOUNDARY, FIXED_WALL_GROUP, FLUID, FLUID_GROUP, ParticleSet, make_particles
from ..probes import INTERPOLATIONS

SOLVERS = ("wcsph", "isph")

POINT_PROBE = {
    "name": Field(REQUIRED, "probe name, unique within its list", str),
    "x": Field(REQUIRED, "horizontal position", float, unit="m"),
    "z": Field(REQUIRED, "vertical position (still water level z = 0)", float, unit="m"),
}
GAUGE = {
    "name": Field(REQUIRED, "gauge name, unique among gauges", str),
    "x": Field(REQUIRED, "horizontal position of the vertical gauge line", float, unit="m"),
}


def common_schema(scene_name: str) -> dict:
    return {
        "scene": Field(scene_name, "built-in scene this file configures", str, choices=(scene_name,)),
        "solver": Field("wcsph", "SPH formulation", str, choices=SOLVERS),
        "kernel": Field("quartic", "smoothing kernel", str, choices=tuple(KERNEL_IDS)),
        "resolution": {
            "dx": Field(0.02, "initial particle spacing", float, gt=0.0, unit="m"),
            "h_over_dx": Field(1.3, "smoothing length over particle spacing", float, ge=1.0, le=2.0),
        },
        "fluid": {
            "density": Field(1000.0, "reference density rho0", float, gt=0.0, unit="kg/m^3"),
            "gravity": Field(9.81, "gravitational acceleration (acts along -z)", float, ge=0.0, unit="m/s^2"),
            "viscosity": Field("artificial", "viscosity model (ISPH has a laminar term only: with artificial or none it runs inviscid)", str, choices=("artificial", "laminar", "none")),
            "alpha": Field(0.01, "Monaghan artificial-viscosity coefficient (viscosity: artificial; WCSPH only)", float, ge=0.0, le=1.0),
            "kinematic_viscosity": Field(1.0e-6, "kinematic viscosity nu (viscosity: laminar)", float, ge=0.0, unit="m^2/s"),
        },
        "time": {
            "end": Field(1.0, "simulated duration", float, gt=0.0, unit="s"),
            "cfl": Field(0.2, "Courant number of the time-step limits", float, gt=0.0, le=1.0),
            "probe_interval": Field(0.01, "sampling interval of probes and diagnostics", float, gt=0.0, unit="s"),
        },
        "wcsph": {
            "sound_speed_factor": Field(10.0, "numerical sound speed c0 over sqrt(g D), D the scene's depth scale", float, ge=3.0, le=100.0),
            "density_diffusion": Field("fourtakas", "delta-SPH density diffusion term", str, choices=("fourtakas", "molteni", "none")),
            "delta": Field(0.1, "delta-SPH coefficient", float, ge=0.0, le=1.0),
            "boundary": Field("dbc", "dummy-particle pressure: dbc (continuity + equation of state, Crespo et al. 2007) or extrapolated from the fluid (Adami et al. 2012)", str, choices=("dbc", "extrapolated")),
            "shifting": Field(False, "Fickian particle shifting (see the shifting section)", bool),
            "gradient_correction": Field(True, "kernel gradient correction of the pressure term: (L_i + L_j)/2 grad W_ij, L the renormalisation matrix of Bonet & Lok (1999), which keeps the pair forces antisymmetric. On by default since 2026-12-23: the plain gradient leaves the quartic lattice shear-stiff (standing-wave period -7.5% against -1.5% corrected, README); false saves L's neighbour pass and its loads per pair (the plain step made 5.8-6.5 M force evaluations/s at 40k particles on 2 threads, the corrected default 5.3-5.8 M; README)", bool),
            "correction_min_determinant": Field(0.6, "gradient correction only where det M_i (1 in a full support) is at least this: the free-surface rows, whose support is truncated, keep the plain gradient (corrected there, the wave tank's surface turned noisy)", float, gt=0.0, le=1.0),
            "correction_blend_width": Field(0.0, "range of det M_i above correction_min_determinant over which the gradient correction fades in (L blended with the identity, weight rising linearly from 0 to 1); 0 switches it on at the threshold", float, ge=0.0, le=1.0),
            "correction_refresh": Field(0.01, "gradient correction: the renormalisation matrices L are kept until some particle has moved this far (in units of h) since they were built, and rebuilt with every neighbour-list rebuild (the particles are re-sorted then); 0 rebuilds them at every rate evaluation, as the correction did when it became the default. Each rebuild is a neighbour pass; at 0.01 the standing wave rebuilt L at 2.5% of its evaluations, its period moved by at most 0.05 points and its decay per period by 0.3 (at 0.02: 0.17 and 1.4; README)", float, ge=0.0, le=1.0),
            "pressure_gradient": Field("hydrostatic_split", "pressure term: symmetric (p_i + p_j) form, or hydrostatic_split: the same form on p minus a still-water hydrostatic reference that is zero above z = -split_clearance and fades in over split_depth below it, whose gradient is added exactly (the background pressure makes the particle lattice shear-elastic)", str, choices=("symmetric", "hydrostatic_split")),
            "split_depth": Field(2.0, "depth over which the hydrostatic_split reference fades in below its clearance, in units of h", float, gt=0.0, le=100.0),
            "split_clearance": Field(None, "depth below the still-water level above which the hydrostatic_split reference is zero: no free-surface particle may carry it, so at least the deepest trough (null: the scene's estimate, e.g. the wave amplitude)", float, ge=0.0, unit="m", nullable=True),
            "neighbour_skin": Field(0.2, "Verlet skin of the neighbour list, in units of h", float, ge=0.0, le=1.0),
        },
        "isph": {
            "free_surface": Field("arc", "free-surface detection (p = 0 rows of the PPE): arc method (Dilts 2000) or position divergence < 1.5", str, choices=("arc", "divergence")),
            "renormalisation": Field(True, "renormalise the pressure gradient (Bonet & Lok 1999)", bool),
            "consistent_operators": Field(True, "PPE operators exact to their order where the free surface truncates the support: the velocity divergence (source and D G rows) renormalised (where divergence_min_determinant allows), each narrow Laplacian row scaled to be exact for |r - r_i|^2 (false: the plain sums, which see only the fluid side of the support)", bool),
            "divergence_min_determinant": Field(0.5, "with consistent_operators, the velocity divergence (source and D G rows) is renormalised only where det M_i (1 in a full support, 0.85 one row under a flat surface) is at least this, fading in over divergence_blend_width: a splash or jet particle that the surface detector does not flag keeps the plain divergence, where its near-singular L (the gradient's accepts det M down to 0.1) would amplify it (the dam break's impact made energy)", float, gt=0.0, le=1.0),
            "divergence_blend_width": Field(0.3, "range of det M_i above divergence_min_determinant over which the divergence's renormalisation fades in (L blended with the identity, weight rising linearly from 0 to 1); 0 switches it on at the threshold", float, ge=0.0, le=1.0),
            "shifting": Field(True, "Fickian particle shifting (see the shifting section)", bool),
            "collision_control": Field(True, "collision control of approaching close pairs (Lee et al. 2011)", bool),
            "collision_distance": Field(0.85, "pair distance below which collision control acts, in units of dx", float, gt=0.0, lt=1.0),
            "restitution": Field(0.2, "restitution coefficient of collision control", float, ge=0.0, le=1.0),
            "wall_stabilisation": Field(0.05, "weight eps of the time-lagged stabilisation of the PPE rows next to walls, D G p + eps (N - D G)(p - p_prev) = source (N the narrow Laplacian): D G is blind to odd-even pressure modes, N penalises them, the lag makes the term vanish for a steady pressure. The default 0.05 was chosen on a wave tank (d/dx = 20); next to the staircase of the moving semicircle at R/dx = 10 the mode still grew at 0.05 and the run failed, at 0.5 it completed (README, 'Vugts' semicircle')", float, ge=0.0, le=1.0),
            "density_invariant_blend": Field(0.0, "weight gamma of the density-invariant source (rho0 - rho_sum)/dt^2 blended into the divergence-free one, on particles with no wall or surface particle within 2h (0: off)", float, ge=0.0, le=1.0),
            "pressure_floor": Field(None, "lowest pressure the projection may leave on a fluid particle: below it the fluid is let go instead of pulled (no tension, as where air can reach it), and the dummies extrapolate the raised pressure; null: none. Without it the large sway (a/T = 0.5) tore the water open under the section at -10 kPa and blew up", float, le=0.0, unit="Pa", nullable=True),
            "ppe_tolerance": Field(1.0e-8, "relative residual at which the PPE solve stops", float, gt=0.0, lt=1.0),
            "ppe_max_iterations": Field(500, "iterations after which an unconverged PPE solve stops the run", int, ge=1),
            "amg_seed": Field(20150901, "seed of the random start vector of the AMG preconditioner's setup: a run is bit-reproducible for one seed; another seed changes the pressure solves at round-off, which the particle flow can amplify, so an ensemble of seeds measures a result's spread", int, ge=0),
            "neighbour_skin": Field(0.5, "Verlet skin of the neighbour list, in units of h", float, ge=0.0, le=1.0),
        },
        "shifting": {
            "coefficient": Field(2.0, "A in D = A h |u| dt (Skillen et al. 2013)", float, gt=0.0, le=20.0),
            "max_shift": Field(0.1, "largest shift per step, in units of dx", float, gt=0.0, le=0.5),
        },
        "output": {
            "snapshot_interval": Field(None, "interval of full particle snapshots (null: none)", float, gt=0.0, unit="s", nullable=True),
        },
        "probes": {
            "gauges": Field([], "wave gauges: free-surface elevation on a vertical line", "records", item=GAUGE),
            "pressure": Field([], "pressure probes (kernel-interpolated from the fluid particles, see interpolation)", "records", item=POINT_PROBE),
            "velocity": Field([], "velocity probes (kernel-interpolated from the fluid particles, see interpolation)", "records", item=POINT_PROBE),
            "interpolation": Field("linear", "point-probe interpolation: linear (kernel-weighted least-squares fit, exact for a linear field where a wall or the free surface cuts the support) or shepard (kernel mean, biased towards the inside there: +11% on hydrostatic pressure one spacing below the surface)", str, choices=INTERPOLATIONS),
        },
    }


@dataclass(frozen=True)
class BodySurface:
    """Quadrature points of a body's wetted surface in its rest position: midpoints, outward unit
    normals and lengths (``solver.geometry.lattice_boundary_faces``), and the boundary group whose
    prescribed motion carries them."""

    group: int
    x: np.ndarray
    z: np.ndarray
    nx: np.ndarray
    nz: np.ndarray
    length: np.ndarray


@dataclass(frozen=True)
class ProbeLayout:
    gauge_names: tuple[str, ...]
    gauge_x: np.ndarray
    pressure_names: tuple[str, ...]
    pressure_x: np.ndarray
    pressure_z: np.ndarray
    velocity_names: tuple[str, ...]
    velocity_x: np.ndarray
    velocity_z: np.ndarray


@dataclass(frozen=True)
class Diagnostic:
    """A scalar recorded with the probes, computed from the particle arrays."""

    long_name: str
    units: str
    compute: Callable[[ParticleSet], float]


@dataclass
class Scene:
    name: str
    config: Section
    particles: ParticleSet
    dx: float
    h: float
    rho0: float
    gravity: float
    sound_speed: float
    depth_scale: float
    bounds: tuple[float, float, float, float]  # a particle outside has escaped the domain
    probes: ProbeLayout
    diagnostics: dict[str, Diagnostic] = field(default_factory=dict)
    motions: list = field(default_factory=list)  # PrescribedMotion of moving boundary groups
    damping: object | None = None  # a damping.DampingLayer, or None: no layer
    force_groups: dict = field(default_factory=dict)  # body name -> boundary group whose hydrodynamic force is recorded (none: no force computed)
    force_surfaces: dict = field(default_factory=dict)  # body name -> BodySurface: its force from the surface pressure is recorded too
    trough_depth: float = 0.0  # deepest expected surface excursion below z = 0: the default wcsph.split_clearance
    attributes: dict = field(default_factory=dict)  # derived scene numbers written to the output (name -> (value, units, long_name))


def sound_speed(cfg: Section, depth_scale: float) -> float:
    """Numerical sound speed of WCSPH; infinite for ISPH (incompressible: densities stay rho0)."""
    if cfg.solver == "isph":
        return math.inf
    return cfg.wcsph.sound_speed_factor * math.sqrt(max(cfg.fluid.gravity, 1e-12) * depth_scale)


@dataclass(frozen=True)
class ProbePoint:
    """A probe a scene places itself (for example under a wave-tank station)."""

    name: str
    x: float
    z: float = 0.0


def probe_layout(cfg: Section, bounds_fluid: tuple[float, float, float, float], extra: dict | None = None) -> ProbeLayout:
    """Validated probe positions: every probe must lie inside the region the fluid can occupy.

    ``extra``: probes the scene generates, {"gauges" | "pressure" | "velocity": [ProbePoint]},
    listed after the scene file's own ones.
    """
    x0, x1, z0, z1 = bounds_fluid
    extra = extra or {}

    def check(kind, records, need_z):
        names = [r.name for r in records]
        for k, r in enumerate(records):
            if not (x0 <= r.x <= x1):
                raise ConfigError(f"probes.{kind}[{k}].x", f"must lie inside the tank, {x0:g} <= x <= {x1:g} m, got {r.x:g}")
            if need_z and not (z0 <= r.z <= z1):
                raise ConfigError(f"probes.{kind}[{k}].z", f"must lie inside the tank, {z0:g} <= z <= {z1:g} m, got {r.z:g}")
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise ConfigError(f"probes.{kind}", f"probe names must be unique, {dup!r} appears twice (names of generated probes included)")
        return tuple(names)

    gauges = list(cfg.probes.gauges) + list(extra.get("gauges", ()))
    pressure = list(cfg.probes.pressure) + list(extra.get("pressure", ()))
    velocity = list(cfg.probes.velocity) + list(extra.get("velocity", ()))
    return ProbeLayout(
        gauge_names=check("gauges", gauges, False),
        gauge_x=np.array([g.x for g in gauges], dtype=np.float64),
        pressure_names=check("pressure", pressure, True),
        pressure_x=np.array([p.x for p in pressure], dtype=np.float64),
        pressure_z=np.array([p.z for p in pressure], dtype=np.float64),
        velocity_names=check("velocity", velocity, True),
        velocity_x=np.array([p.x for p in velocity], dtype=np.float64),
        velocity_z=np.array([p.z for p in velocity], dtype=np.float64),
    )


def closed_tank_particles(cfg: Section, fluid_x, fluid_z, fluid_area, length, bottom, wall_top, surface_level, c0):
    """Fluid particles plus three layers of fixed dummy walls (bottom, both sides), hydrostatic
    where the water touches them.

    Where the water stops short of the far wall (the dam break's column), the walls beyond its
    edge are dry and start at rho0: DBC dummies change density only through their fluid
    neighbours and never fall below rho0, so a dry floor given the column's hydrostatic density
    kept rho g H (5 kPa under the default column) until the surge reached it."""
    dx = cfg.resolution.dx
    rho0, g = cfg.fluid.density, cfg.fluid.gravity
    fluid = make_particles(
        fluid_x, fluid_z, area=fluid_area,
        rho=hydrostatic_density(fluid_z, surface_level, rho0, g, c0), kind=FLUID, group=FLUID_GROUP,
    )
    wx, wz = box_walls(0.0, length, bottom, wall_top, dx)
    wall_rho = hydrostatic_density(wz, surface_level, rho0, g, c0)
    water_edge = float(np.max(fluid_x)) + 0.5 * dx  # the last fluid column's cell edge
    if water_edge < length - 0.5 * dx:
        wall_rho = np.where(wx > water_edge, rho0, wall_rho)
    walls = make_particles(
        wx, wz, area=dx * dx,
        rho=wall_rho, kind=BOUNDARY, group=FIXED_WALL_GROUP,
    )
    return ParticleSet.concatenate([fluid, walls])


#: a scene larger than this is a typo in resolution.dx, not a run this solver is meant for
MAX_PARTICLES = 5_000_000


def require_particle_budget(area: float, dx: float):
    n = area / dx / dx  # not dx * dx: that underflows to 0 for absurd dx
    if n > MAX_PARTICLES:
        raise ConfigError("resolution.dx", f"gives about {n:.3g} particles, more than {MAX_PARTICLES:,}; use dx >= {(area / MAX_PARTICLES) ** 0.5:.3g} m")


def require_on_lattice(field_path: str, length: float, dx: float, why: str = "so the water and the walls fill whole cells") -> int:
    """Cells of side dx in ``length``, which must be a whole number of them: fluid particles sit
    at cell centres from a wall line, so a length off the lattice leaves a gap of part of a cell
    at the far wall, or a surface off its nominal level (dx = 0.03 in a 0.5 m depth put it 1 cm
    high, which the hydrostatic state and the gauges' zero do not know)."""
    cells = lattice_count(length, dx)  # refuses an absurd resolution.dx by name first
    n = length / dx
    if abs(n - cells) > 1e-6 * max(1.0, n) or cells < 1:
        whole = max(cells, 1)
        raise ConfigError(field_path, f"must be a whole multiple of resolution.dx = {dx:g} m {why}, got {length:g} m ({n:.4g} dx); use dx = {length / whole:.6g} m or a length of {whole * dx:.6g} m")
    return cells


def require_resolved(field_path: str, length: float, dx: float, minimum_cells: int, what: str):
    if length / dx < minimum_cells:
        raise ConfigError(field_path, f"{what} spans only {length / dx:.1f} particle spacings; needs >= {minimum_cells} (decrease resolution.dx or enlarge it)")
