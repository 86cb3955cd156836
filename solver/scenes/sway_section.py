"""sway_section: a floating rectangular or semicircular section in forced sinusoidal sway on calm water.

The radiation problem of the study (design.md, "Radiation"). Layout (x across the tank, z up,
still water at z = 0, bottom at z = -d, the section centred at x = 0):

* section: beam B, draft T, freeboard above z = 0, built as three layers of dummy particles inside
  its wetted surface; above the water the sides continue vertically up to the freeboard.
  ``section.shape`` is a rectangle (the sides and a flat bottom) or a semicircle of radius
  R = B/2 = T (Vugts' 1968 experiments): the lattice points of the fluid's own lattice that lie
  inside the circle and within three spacings of it, so the wetted surface is the lattice's
  staircase around the circle, and fluid and body particles are never closer than dx. It sways as x(t) = r(t) a sin(omega t), r(t) the C2 ramp of ``solver.motion``
  over ``motion.ramp_periods`` periods, and does not heave or roll.
* the horizontal hydrodynamic force on it is recorded as ``force_x_section`` (N per metre of
  span, ``solver.body_force``), with its displacement ``sway_displacement``; analysis.sway_comparison
  turns the two into added mass and damping, F = -a22 x'' - b22 x'. Both estimates of the force
  are recorded as well, ``pair_force_x_section`` and ``surface_force_x_section``;
  ``force_x_section`` is the solver's own (its integrator's ``body_force_estimate``: the
  surface pressure for ISPH, the pair reaction for WCSPH).
* radiated waves run to both ends, where a damping layer each (one wavelength long unless set)
  absorbs them; the layers start ``tank.gap_wavelengths`` wavelengths from the section's sides.
  Fixed walls (three layers) close the tank.
* wave gauges at ``stations.gauges_wavelengths`` wavelengths from each side of the section
  (eta_left_<x>L, eta_right_<x>L) record the radiated waves.

The frequency is given as ``motion.omega_prime`` = omega sqrt(B / (2 g)) (Vugts' convention) or as
``motion.period``: exactly one. B/2, T and the freeboard must be whole multiples of dx, so that
the faces lie on the particle lattice.
"""

import math

import numpy as np

from ..config import ConfigError, Field, with_defaults
from ..damping import DampingLayer, DampingLayers
from ..geometry import box_walls, fill_rectangle, hydrostatic_density, lattice_boundary_faces, lattice_count
from ..motion import PrescribedMotion, RampedSine
from ..particles import BOUNDARY, FIXED_WALL_GROUP, FLUID, FLUID_GROUP, ParticleSet, make_particles
from ..wave_theory import wavenumber
from .common import BodySurface, Diagnostic, ProbePoint, Scene, common_schema, probe_layout, require_on_lattice, require_particle_budget, require_resolved, sound_speed

NAME = "sway_section"
SUMMARY = "floating rectangular or semicircular section in forced sway on calm water; sway force for added mass and damping"

SECTION_GROUP = 1
SHAPES = ("rectangle", "semicircle")
LAYERS = 3
#: the surface displacement next to a swaying wall is of the order of the sway amplitude; twice it
#: keeps every surface particle above the WCSPH split reference (``Scene.trough_depth``)
TROUGH_OVER_AMPLITUDE = 2.0

SCHEMA = with_defaults(
    {
        **common_schema(NAME),
        "tank": {
            "depth": Field(0.5, "still-water depth d", float, gt=0.0, unit="m"),
            "height": Field(0.8, "height of the end walls above the bottom", float, gt=0.0, unit="m"),
            "gap_wavelengths": Field(1.0, "distance from each side of the section to its damping layer, in radiated wavelengths", float, gt=0.0, le=20.0),
        },
        "section": {
            "shape": Field("rectangle", "shape of the wetted section", str, choices=SHAPES),
            "beam": Field(0.2, "beam B (width at the waterline)", float, gt=0.0, unit="m"),
            "draft": Field(0.1, "draft T (depth of the keel below the still-water level; B/2 for a semicircle)", float, gt=0.0, unit="m"),
            "freeboard": Field(0.1, "height of the section above the still-water level", float, gt=0.0, unit="m"),
        },
        "motion": {
            "amplitude": Field(0.01, "sway amplitude a of x(t) = a sin(omega t)", float, gt=0.0, unit="m"),
            "omega_prime": Field(1.0, "non-dimensional frequency omega sqrt(B / (2 g)) (null: from motion.period)", float, gt=0.0, unit="1", nullable=True),
            "period": Field(None, "sway period (null: from motion.omega_prime)", float, gt=0.0, unit="s", nullable=True),
            "ramp_periods": Field(2.0, "duration of the motion ramp, in periods", float, ge=0.0, le=20.0),
        },
        "damping": {
            "length": Field(None, "length of each damping layer (null: one radiated wavelength)", float, gt=0.0, unit="m", nullable=True),
            "strength": Field(3.0, "largest relaxation rate at the end walls, in units of omega", float, gt=0.0, le=100.0),
        },
        "stations": {
            "gauges_wavelengths": Field([0.5], "distances of the wave gauges from each side of the section, in radiated wavelengths", "floats", gt=0.0),
        },
    },
    {
        "resolution.dx": 0.01,
        "time.end": 6.0,
        "time.probe_interval": 0.01,
    },
)


def sway_frequency(cfg) -> float:
    """Angular frequency of the sway (rad/s)."""
    m, g = cfg.motion, cfg.fluid.gravity
    if (m.omega_prime is None) == (m.period is None):
        raise ConfigError("motion.omega_prime", "give exactly one of motion.omega_prime and motion.period (set the other to null)")
    if g <= 0.0:
        raise ConfigError("fluid.gravity", "must be > 0 for a floating section, got 0")
    if m.period is not None:
        return 2.0 * math.pi / m.period
    return m.omega_prime / math.sqrt(cfg.section.beam / (2.0 * g))


def _inside_section(x, z, half_beam, draft, semicircle):
    """Points inside the section (a rectangle, or a semicircle of radius half_beam below z = 0),
    which above the still-water level continues as the rectangle |x| < half_beam."""
    if semicircle:
        return np.where(z < 0.0, x * x + z * z < half_beam * half_beam, np.abs(x) < half_beam)
    return (np.abs(x) < half_beam) & (z > -draft)


def build(cfg) -> Scene:
    dx, tank, sec, g, rho0 = cfg.resolution.dx, cfg.tank, cfg.section, cfg.fluid.gravity, cfg.fluid.density
    d = tank.depth
    h = cfg.resolution.h_over_dx * dx
    omega = sway_frequency(cfg)
    period = 2.0 * math.pi / omega
    k = float(wavenumber(omega, d, g))
    wavelength = 2.0 * math.pi / k
    amplitude = cfg.motion.amplitude

    half_beam_cells = require_on_lattice("section.beam", 0.5 * sec.beam, dx, "so the section's faces lie on the lattice")
    draft_cells = require_on_lattice("section.draft", sec.draft, dx, "so the section's faces lie on the lattice")
    freeboard_cells = require_on_lattice("section.freeboard", sec.freeboard, dx, "so the section's faces lie on the lattice")
    half_beam, draft, freeboard = half_beam_cells * dx, draft_cells * dx, freeboard_cells * dx
    require_on_lattice("tank.depth", d, dx, "so the top particle row lies dx/2 under the still-water level")
    semicircle = sec.shape == "semicircle"
    if semicircle and draft_cells != half_beam_cells:
        raise ConfigError("section.draft", f"must equal half the beam for a semicircle (radius B/2 = {half_beam:g} m), got {draft:g} m")
    require_resolved("section.draft", draft, dx, 4, "the draft")
    require_resolved("motion.omega_prime" if cfg.motion.omega_prime is not None else "motion.period", wavelength, dx, 10, "the radiated wavelength")
    if d - draft < 4 * dx:
        raise ConfigError("section.draft", f"leaves {(d - draft) / dx:.1f} dx of water under the section (depth {d:g} m); needs >= 4 dx")
    if amplitude >= 0.5 * sec.beam:
        raise ConfigError("motion.amplitude", f"must be below half the beam ({0.5 * sec.beam:g} m) for a radiation problem, got {amplitude:g}")
    if freeboard <= TROUGH_OVER_AMPLITUDE * amplitude + 2.0 * dx:
        raise ConfigError("section.freeboard", f"must exceed {TROUGH_OVER_AMPLITUDE:g} a + 2 dx = {TROUGH_OVER_AMPLITUDE * amplitude + 2 * dx:.4g} m so the run-up stays off the top, got {freeboard:g}")
    if tank.height <= d + max(freeboard, TROUGH_OVER_AMPLITUDE * amplitude) + 2.0 * dx:
        raise ConfigError("tank.height", f"must exceed depth + freeboard + 2 dx = {d + freeboard + 2 * dx:.4g} m, got {tank.height:g}")

    damping_length = cfg.damping.length if cfg.damping.length is not None else wavelength
    gap = tank.gap_wavelengths * wavelength
    half_length = lattice_count(half_beam + gap + damping_length, dx) * dx
    stations = [float(s) for s in cfg.stations.gauges_wavelengths]
    damping_start = half_length - damping_length
    for kind in ("pressure", "velocity"):  # a point probe needs fluid around it, not the body
        for i, point in enumerate(getattr(cfg.probes, kind)):
            if abs(point.x) < half_beam + amplitude and point.z > -draft:
                raise ConfigError(f"probes.{kind}[{i}]", f"({point.x:g}, {point.z:g}) m lies where the section sweeps (|x| < B/2 + a = {half_beam + amplitude:.4g} m above its keel at z = {-draft:g} m); move it into the water")
    sweep = half_beam + amplitude + 2.0 * h  # the section's kernel support at its farthest
    if sweep >= damping_start:
        raise ConfigError("tank.gap_wavelengths", f"leaves the damping layer {damping_start - half_beam:.4g} m from the section's side, inside the reach of its motion and kernel support, a + 2h = {sweep - half_beam:.4g} m; increase it")
    for i, s in enumerate(stations):
        if half_beam + s * wavelength >= damping_start:
            raise ConfigError(f"stations.gauges_wavelengths[{i}]", f"puts a gauge {s * wavelength:.4g} m from the section, in the damping layer (starts {damping_start - half_beam:.4g} m from it); increase tank.gap_wavelengths or move the gauge")
        if s * wavelength < amplitude + 2.0 * h:
            raise ConfigError(f"stations.gauges_wavelengths[{i}]", f"puts a gauge within a + 2h = {amplitude + 2 * h:.4g} m of the section's side, where the section sweeps; move it out")
    require_particle_budget(2.0 * half_length * tank.height, dx)

    c0 = sound_speed(cfg, d)
    fx, fz = fill_rectangle(-half_length, half_length, -d, 0.0, dx)
    outside = ~_inside_section(fx, fz, half_beam, draft, semicircle)
    fx, fz = fx[outside], fz[outside]
    fluid = make_particles(fx, fz, area=dx * dx, rho=hydrostatic_density(fz, 0.0, rho0, g, c0), kind=FLUID, group=FLUID_GROUP)
    wx, wz = box_walls(-half_length, half_length, -d, tank.height - d, dx)
    walls = make_particles(wx, wz, area=dx * dx, rho=hydrostatic_density(wz, 0.0, rho0, g, c0), kind=BOUNDARY, group=FIXED_WALL_GROUP)
    sx, sz = fill_rectangle(-half_beam, half_beam, -draft, freeboard, dx)
    inside = _inside_section(sx, sz, half_beam, draft, semicircle)
    surface = BodySurface(SECTION_GROUP, *lattice_boundary_faces(sx, sz, inside, dx))
    lattice_area = float(np.count_nonzero(inside & (sz < 0.0))) * dx * dx
    shell = inside & ~_inside_section(sx, sz, half_beam - LAYERS * dx, draft - LAYERS * dx, semicircle)
    sx, sz = sx[shell], sz[shell]
    section = make_particles(sx, sz, area=dx * dx, rho=hydrostatic_density(sz, 0.0, rho0, g, c0), kind=BOUNDARY, group=SECTION_GROUP)
    particles = ParticleSet.concatenate([fluid, walls, section])
    sway = RampedSine(amplitude=amplitude, omega=omega, ramp=cfg.motion.ramp_periods * period)

    gauges = []
    for s in stations:
        gauges.append(ProbePoint(f"eta_left_{s:.2f}L", -(half_beam + s * wavelength)))
        gauges.append(ProbePoint(f"eta_right_{s:.2f}L", half_beam + s * wavelength))

    def sway_displacement(p):
        sel = p.group == SECTION_GROUP
        return float(np.mean(p.x[sel] - p.x_rest[sel]))

    rate = cfg.damping.strength * omega
    area = 0.5 * math.pi * half_beam**2 if semicircle else 2.0 * half_beam * draft
    return Scene(
        name=NAME, config=cfg, particles=particles, dx=dx, h=h,
        rho0=rho0, gravity=g, sound_speed=c0, depth_scale=d,
        bounds=(-half_length - LAYERS * dx, half_length + LAYERS * dx, -d - LAYERS * dx, 4 * tank.height),
        probes=probe_layout(cfg, (-half_length, half_length, -d, tank.height - d), {"gauges": gauges}),
        motions=[PrescribedMotion(SECTION_GROUP, sway)],
        damping=DampingLayers((DampingLayer(damping_start, damping_length, rate, 1), DampingLayer(-damping_start, damping_length, rate, -1))),
        force_groups={"section": SECTION_GROUP},
        force_surfaces={"section": surface},
        trough_depth=TROUGH_OVER_AMPLITUDE * amplitude,
        diagnostics={"sway_displacement": Diagnostic("sway displacement of the section from its mean position", "m", sway_displacement)},
        attributes={
            "sway_omega": (omega, "rad s-1", "angular frequency of the sway"),
            "sway_omega_prime": (omega * math.sqrt(sec.beam / (2.0 * g)), "1", "omega sqrt(B / (2 g)) (Vugts 1968)"),
            "sway_amplitude": (amplitude, "m", "sway amplitude a of x(t) = a sin(omega t) after the ramp"),
            "sway_ramp_duration": (sway.ramp, "s", "duration of the motion ramp (solver.motion.RampedSine)"),
            "wave_number": (k, "rad m-1", "wavenumber of the radiated waves, omega^2 = g k tanh(kd)"),
            "section_beam": (2.0 * half_beam, "m", "beam B"),
            "section_draft": (draft, "m", "draft T"),
            "section_area": (area, "m2", "immersed area (B T, or pi R^2 / 2 for a semicircle)"),
            "section_lattice_area": (lattice_area, "m2", "immersed area of the particle layout: dx^2 times the lattice cells whose centres lie inside the wetted section"),
            "tank_depth": (d, "m", "still-water depth"),
            "tank_half_length": (half_length, "m", "from the section's centre to each end wall"),
            "damping_start": (damping_start, "m", "|x| where each damping layer begins"),
            "damping_length": (damping_length, "m", "length of each damping layer"),
            "damping_max_rate": (rate, "s-1", "relaxation rate at the end walls"),
            "gravity": (g, "m s-2", "gravitational acceleration"),
            "density": (rho0, "kg m-3", "reference density"),
        },
    )
