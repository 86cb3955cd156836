"""wave_tank: regular waves from a piston paddle, absorbed by a damping layer at the far end.

Layout (x along the tank, z up, still water at z = 0, bottom at z = -d):

* paddle: three layers of dummy particles whose face is at x = X(t), X(t) = r(t) (S/2) sin(omega t)
  with r(t) a smooth (C2) ramp from 0 to 1 over ``wave.ramp_periods`` periods (position, velocity and
  acceleration continuous). The stroke S comes from the linear piston transfer function (Biesel)
  H/S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd) for the target height H, so the linear far field is
  eta = (H/2) cos(kx - omega t) with the phase of ``analysis.wavemaker``.
  With ``wave.stop_periods`` the paddle ramps down the same way from that time on and comes to
  rest: a wave packet, for following the energy of waves that have left the paddle.
* fixed walls: the bottom (extended behind the paddle's farthest backward position) and the end
  wall at x = tank.length, three layers each.
* damping layer: the last ``damping.length`` metres before the end wall (default: one
  wavelength), velocities relaxed at rate max_rate xi^2, max_rate = damping.strength * omega.
  The layer reflects a little (measured: 1.7 points of the first harmonic at the gauge nearest
  it, ISPH, kd = 2.5, d/dx = 20), so the default tank puts its start far enough beyond the
  farthest station that its reflection returns there only after ``REFLECTION_FREE_PERIODS``
  steady periods (``reflection_free_gap``); ``analysis.wave_tank`` ends each probe's window there.
* stations: at each x/L in ``stations.gauges_wavelengths`` a wave gauge ``eta_<x/L>L``; under the
  station ``stations.profile_wavelengths`` a column of ``stations.profile_points`` velocity and
  pressure probes from one spacing above the bottom to below the wave trough (the probe's kernel
  support stays submerged). They are added to any probes the scene file lists.

The target wave is given by ``wave.kd`` or ``wave.period``, and ``wave.steepness`` (H/L) or
``wave.height``: exactly one of each pair.
"""

import math

import numpy as np

from ..config import ConfigError, Field, with_defaults
from ..damping import DampingLayer
from ..geometry import fill_rectangle, hydrostatic_density, lattice_count
from ..motion import PrescribedMotion, RampedSine
from ..particles import BOUNDARY, FIXED_WALL_GROUP, FLUID, FLUID_GROUP, ParticleSet, make_particles
from ..wave_theory import group_velocity, piston_height_to_stroke, wavenumber
from .common import Diagnostic, ProbePoint, Scene, common_schema, probe_layout, require_on_lattice, require_particle_budget, require_resolved, sound_speed

NAME = "wave_tank"
SUMMARY = "regular waves from a piston paddle into a damping layer; gauges against linear wavemaker theory"

PADDLE_GROUP = 1
#: Miche's limit for a progressive wave: H/L = 0.142 tanh(kd)
BREAKING_STEEPNESS = 0.142
LAYERS = 3
#: whole steady periods the farthest station of the default tank sees before a reflection from the
#: start of the damping layer can return to it
REFLECTION_FREE_PERIODS = 3
#: periods past the ramp's passage after which a window opens: the front's dispersive smearing
#: (analysis.harmonics.steady_window; the default tank and the study's run lengths allow for it)
FRONT_MARGIN_PERIODS = 1.0
#: periods by which a window closes before a reflection's group-velocity front is back: its
#: dispersive precursors arrive ahead of it (measured: a 2% reflection 0.7-1.1 periods early, ISPH
#: kd = 2.5, d/dx = 20); analysis.wave_tank closes its windows by it, the default tank makes room
REFLECTION_MARGIN_PERIODS = 1.0


def reflection_free_gap(omega: float, depth: float, g: float, ramp_periods: float, periods: float = REFLECTION_FREE_PERIODS) -> float:
    """Distance from a station to the start of the damping layer such that a reflection from there
    leaves the station ``periods`` whole steady periods: the window of ``analysis.wave_tank`` opens
    once the front (at the group velocity cg), the ramp and one period of margin have passed, and
    closes ``REFLECTION_MARGIN_PERIODS`` before the reflection, which travels the gap twice at cg,
    is back. At least one wavelength."""
    period = 2.0 * math.pi / omega
    wavelength = 2.0 * math.pi / float(wavenumber(omega, depth, g))
    cg = float(group_velocity(omega, depth, g))
    return max(wavelength, 0.5 * cg * (ramp_periods + FRONT_MARGIN_PERIODS + periods + REFLECTION_MARGIN_PERIODS) * period)

SCHEMA = with_defaults(
    {
        **common_schema(NAME),
        "tank": {
            "depth": Field(0.5, "still-water depth d", float, gt=0.0, unit="m"),
            "length": Field(None, "from the paddle's mean position to the end wall (null: the farthest station + the reflection-free gap + the damping layer)", float, gt=0.0, unit="m", nullable=True),
            "height": Field(0.8, "height of the paddle and the end wall above the bottom", float, gt=0.0, unit="m"),
        },
        "wave": {
            "kd": Field(1.0, "target relative depth k d (null: from wave.period)", float, gt=0.0, unit="1", nullable=True),
            "period": Field(None, "target wave period T (null: from wave.kd)", float, gt=0.0, unit="s", nullable=True),
            "steepness": Field(0.02, "target steepness H/L (null: from wave.height)", float, gt=0.0, unit="1", nullable=True),
            "height": Field(None, "target wave height H (null: from wave.steepness)", float, gt=0.0, unit="m", nullable=True),
            "ramp_periods": Field(2.0, "duration of the paddle ramp r(t) = t/T_r - sin(2 pi t/T_r)/(2 pi), in wave periods", float, ge=0.0, le=20.0),
            "stop_periods": Field(None, "time at which the paddle starts to ramp down to rest (over wave.ramp_periods), in wave periods; a wave packet (null: the paddle runs to the end)", float, gt=0.0, nullable=True),
        },
        "damping": {
            "length": Field(None, "length of the damping layer before the end wall (null: one wavelength; shorter than a wavelength reflects)", float, gt=0.0, unit="m", nullable=True),
            "strength": Field(3.0, "largest relaxation rate at the end wall, in units of omega", float, gt=0.0, le=100.0),
        },
        "stations": {
            "gauges_wavelengths": Field([0.5, 1.0, 1.5, 2.0], "x/L of the generated wave gauges (gauge names eta_<x/L>L)", "floats", gt=0.0),
            "profile_wavelengths": Field(1.0, "x/L of the generated column of velocity and pressure probes (null: none)", float, gt=0.0, nullable=True),
            "profile_points": Field(8, "number of probes in that column", int, ge=1, le=200),
        },
    },
    {
        "resolution.dx": 0.025,
        "time.end": 20.0,
        "time.probe_interval": 0.02,
    },
)


def wave_parameters(cfg):
    """(omega, k, H, S) of the target wave: angular frequency, wavenumber, height, paddle stroke."""
    w, d, g = cfg.wave, cfg.tank.depth, cfg.fluid.gravity
    if (w.kd is None) == (w.period is None):
        raise ConfigError("wave.kd", "give exactly one of wave.kd and wave.period (set the other to null)")
    if (w.steepness is None) == (w.height is None):
        raise ConfigError("wave.steepness", "give exactly one of wave.steepness and wave.height (set the other to null)")
    if g <= 0.0:
        raise ConfigError("fluid.gravity", "must be > 0 for a wave tank, got 0")
    if w.kd is not None:
        k = w.kd / d
        omega = math.sqrt(g * k * math.tanh(w.kd))
    else:
        omega = 2.0 * math.pi / w.period
        k = float(wavenumber(omega, d, g))
    kd = k * d
    length = 2.0 * math.pi / k
    height = w.height if w.height is not None else w.steepness * length
    limit = BREAKING_STEEPNESS * math.tanh(kd)
    if height / length > limit:
        key = "wave.height" if w.height is not None else "wave.steepness"
        raise ConfigError(key, f"gives H/L = {height / length:.4g}, beyond the breaking limit 0.142 tanh(kd) = {limit:.4g} at kd = {kd:.4g}; use H <= {limit * length:.4g} m")
    stroke = height / float(piston_height_to_stroke(kd))
    return omega, k, height, stroke


def build(cfg) -> Scene:
    dx, tank, g, rho0 = cfg.resolution.dx, cfg.tank, cfg.fluid.gravity, cfg.fluid.density
    d = tank.depth
    h = cfg.resolution.h_over_dx * dx
    omega, k, height, stroke = wave_parameters(cfg)
    wavelength = 2.0 * math.pi / k
    period = 2.0 * math.pi / omega
    st = cfg.stations

    damping_length = cfg.damping.length if cfg.damping.length is not None else wavelength
    if damping_length < wavelength * (1.0 - 1e-9):
        raise ConfigError("damping.length", f"must be at least one wavelength, L = {wavelength:.4g} m, or the layer reflects; got {damping_length:g}")
    stations = [float(s) for s in st.gauges_wavelengths]
    farthest = max(stations + ([st.profile_wavelengths] if st.profile_wavelengths is not None else []), default=0.0)
    gap = reflection_free_gap(omega, d, g, cfg.wave.ramp_periods)
    length = tank.length if tank.length is not None else lattice_count(farthest * wavelength + gap + damping_length, dx) * dx + dx
    length = lattice_count(length, dx) * dx  # the end wall on the lattice
    damping_start = length - damping_length
    if damping_start <= 0.0:
        raise ConfigError("damping.length", f"the damping layer ({damping_length:.4g} m) is longer than the tank ({length:.4g} m); lengthen tank.length or shorten the layer")

    # the lattice before the stroke: a depth or a wavelength it cannot hold is the first thing
    # wrong with such a tank (the wavelength named after the field that set it)
    require_resolved("tank.depth", d, dx, 4, "the water depth")
    require_on_lattice("tank.depth", d, dx, "so the top particle row lies dx/2 under the still-water level")
    if tank.length is not None:
        require_on_lattice("tank.length", tank.length, dx, "so the end wall lies on the lattice")
    require_resolved("wave.period" if cfg.wave.period is not None else "wave.kd", wavelength, dx, 10, "a wavelength")

    # The paddle sweeps 0 <= |x| <= S/2: generated and listed probes must lie downstream of it,
    # and the stations upstream of the damping layer (a station in the layer measures the layer).
    reach = 0.5 * stroke
    profile = [st.profile_wavelengths * wavelength] if st.profile_wavelengths is not None else []
    first_probe = min([s * wavelength for s in stations] + profile + [r.x for r in (*cfg.probes.gauges, *cfg.probes.pressure, *cfg.probes.velocity)], default=math.inf)
    if reach + 2.0 * h >= min(damping_start, first_probe):
        raise ConfigError("wave.height" if cfg.wave.height is not None else "wave.steepness", f"needs a paddle stroke S = {stroke:.4g} m whose forward reach S/2 + 2h = {reach + 2 * h:.4g} m passes the first probe or the damping layer at x = {min(damping_start, first_probe):.4g} m; use a smaller wave or move the probes")
    for i, s in enumerate(stations):
        if s * wavelength >= damping_start:
            raise ConfigError(f"stations.gauges_wavelengths[{i}]", f"x = {s * wavelength:.4g} m lies in the damping layer, which starts at {damping_start:.4g} m; lengthen the tank or move the station")
    if profile and profile[0] >= damping_start:
        raise ConfigError("stations.profile_wavelengths", f"puts the probe column at x = {profile[0]:.4g} m, in the damping layer, which starts at {damping_start:.4g} m; lengthen the tank or move the column")
    if tank.height <= d + height + 2.0 * dx:
        raise ConfigError("tank.height", f"must exceed depth + H + 2 dx = {d + height + 2 * dx:.4g} m so waves stay inside, got {tank.height:g}")
    behind = lattice_count(reach, dx) + LAYERS + 2  # bottom columns behind the paddle face
    require_particle_budget((length + (behind + LAYERS) * dx) * tank.height, dx)

    c0 = sound_speed(cfg, d)
    wall_top = tank.height - d
    fx, fz = fill_rectangle(0.0, length, -d, 0.0, dx)
    fluid = make_particles(fx, fz, area=dx * dx, rho=hydrostatic_density(fz, 0.0, rho0, g, c0), kind=FLUID, group=FLUID_GROUP)

    rows = -d + dx * (np.arange(lattice_count(tank.height, dx)) + 0.5)
    layer = dx * (np.arange(LAYERS) + 0.5)
    px, pz = (a.ravel() for a in np.meshgrid(-layer, rows, indexing="ij"))
    ex, ez = (a.ravel() for a in np.meshgrid(length + layer, rows, indexing="ij"))
    n_columns = lattice_count(length, dx)
    bottom_cols = dx * (np.arange(-behind, n_columns + LAYERS) + 0.5)
    bx, bz = (a.ravel() for a in np.meshgrid(bottom_cols, -d - layer, indexing="ij"))

    def walls(x, z, group):
        return make_particles(x, z, area=dx * dx, rho=hydrostatic_density(z, 0.0, rho0, g, c0), kind=BOUNDARY, group=group)

    particles = ParticleSet.concatenate([fluid, walls(np.concatenate((bx, ex)), np.concatenate((bz, ez)), FIXED_WALL_GROUP), walls(px, pz, PADDLE_GROUP)])
    stop = math.inf if cfg.wave.stop_periods is None else cfg.wave.stop_periods * period
    try:  # RampedSine holds the rule; the scene names the field
        paddle = RampedSine(amplitude=reach, omega=omega, ramp=cfg.wave.ramp_periods * period, stop=stop)
    except ValueError:
        raise ConfigError("wave.stop_periods", f"must be at least wave.ramp_periods ({cfg.wave.ramp_periods:g}), which must be > 0 so the paddle ramps down smoothly; got {cfg.wave.stop_periods:g}") from None

    generated = {"gauges": [ProbePoint(f"eta_{s:.2f}L", s * wavelength) for s in stations]}
    if st.profile_wavelengths is not None:
        x_profile = st.profile_wavelengths * wavelength
        z_top = -(0.5 * height + 2.0 * h)
        z_bottom = -d + dx
        if z_top <= z_bottom:
            raise ConfigError("stations.profile_points", f"no room for a probe column: the wave trough's kernel support reaches the bottom (depth {d:g} m, H = {height:.4g} m, 2h = {2 * h:.4g} m)")
        zs = np.linspace(z_bottom, z_top, st.profile_points) if st.profile_points > 1 else np.array([0.5 * (z_bottom + z_top)])
        generated["velocity"] = [ProbePoint(f"v_{st.profile_wavelengths:.2f}L_z{zk:+.4f}", x_profile, float(zk)) for zk in zs]
        generated["pressure"] = [ProbePoint(f"p_{st.profile_wavelengths:.2f}L_z{zk:+.4f}", x_profile, float(zk)) for zk in zs]

    def paddle_position(p):
        sel = p.group == PADDLE_GROUP
        return float(np.mean(p.x[sel] - p.x_rest[sel]))

    return Scene(
        name=NAME, config=cfg, particles=particles, dx=dx, h=h,
        rho0=rho0, gravity=g, sound_speed=c0, depth_scale=d,
        bounds=(-(behind + LAYERS) * dx, length + LAYERS * dx, -d - LAYERS * dx, 4 * tank.height),
        probes=probe_layout(cfg, (reach, length, -d, wall_top), generated),
        motions=[PrescribedMotion(PADDLE_GROUP, paddle)],
        damping=DampingLayer(damping_start, damping_length, cfg.damping.strength * omega),
        # the linear trough; measured on the coarse tank (d/dx = 10, kd = 1), WCSPH height at L/2:
        # -24.9% with H/2, -33% with H (a deeper clearance leaves more background pressure)
        trough_depth=0.5 * height,
        diagnostics={"paddle_position": Diagnostic("paddle displacement from its mean position", "m", paddle_position)},
        attributes={
            "wave_omega": (omega, "rad s-1", "angular frequency of the paddle motion"),
            "wave_number": (k, "rad m-1", "linear wavenumber of the target wave, omega^2 = g k tanh(kd)"),
            "wave_height_target": (height, "m", "target wave height H (linear far field)"),
            "paddle_stroke": (stroke, "m", "paddle stroke S (peak to peak) from the Biesel transfer function"),
            "paddle_ramp_duration": (paddle.ramp, "s", "duration of the paddle ramp (solver.motion.RampedSine)"),
            "paddle_stop_time": (paddle.stop if math.isfinite(paddle.stop) else math.nan, "s", "time at which the paddle starts to ramp down to rest (NaN: it runs to the end)"),
            "tank_length": (length, "m", "from the paddle's mean position to the end wall"),
            "tank_depth": (d, "m", "still-water depth"),
            "damping_start": (damping_start, "m", "x where the damping layer begins"),
            "damping_length": (damping_length, "m", "length of the damping layer"),
            "damping_max_rate": (cfg.damping.strength * omega, "s-1", "relaxation rate at the end of the damping layer"),
            "gravity": (g, "m s-2", "gravitational acceleration"),
            "density": (rho0, "kg m-3", "reference density"),
        },
    )
