"""The time loop: advance, sample probes, check health, write output, report progress."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from .energy_budget import fluid_kinetic_energy, fluid_potential_energy
from .errors import HealthError
from .body_force import group_force_x, pair_force_moment, surface_force
from .integrators import INTEGRATORS, make_integrator
from .kernels import kernel_id
from .motion import apply_motions
from .particles import FLUID, ParticleSet
from .probes import gauge_elevations, interpolate


@dataclass
class RunSummary:
    status: str
    t: float
    steps: int
    wall_time_loop_s: float
    compile_time_s: float
    n_particles: int
    neighbour_builds: int
    #: WCSPH with gradient correction: how many times the renormalisation matrices were built
    #: (None where the solver keeps none)
    correction_builds: int | None = None

    @property
    def particle_steps_per_s(self) -> float:
        return self.n_particles * self.steps / self.wall_time_loop_s if self.wall_time_loop_s > 0 else float("nan")


class Progress:
    """One status line on a terminal: simulated time, steps per second, ETA."""

    def __init__(self, t_end: float, stream=sys.stderr, every: float = 0.5):
        self.t_end, self.stream, self.every = t_end, stream, every
        self.start()

    def start(self, t: float = 0.0, steps: int = 0):
        """Rates and ETA from here on: a resumed run starts at its checkpoint's ``t`` and ``steps``."""
        self.t0 = time.perf_counter()
        self.t_start, self.steps_start = t, steps
        self.last = -math.inf

    def update(self, t: float, steps: int, force: bool = False):
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        wall = now - self.t0
        rate = (steps - self.steps_start) / wall if wall > 0 else 0.0
        done = t - self.t_start
        eta = wall * (self.t_end - t) / done if done > 0 else math.inf
        eta_text = time.strftime("%H:%M:%S", time.gmtime(eta)) if math.isfinite(eta) else "--:--:--"
        self.stream.write(f"\r  t = {t:8.4f} / {self.t_end:g} s  {100 * t / self.t_end:5.1f}%  {rate:8.0f} steps/s  ETA {eta_text} ")
        self.stream.flush()

    def close(self, t, steps):
        self.update(t, steps, force=True)
        self.stream.write("\n")


def force_series_name(body: str, estimate: str | None = None) -> str:
    """``force_x_<body>``: the scene's force estimate (``primary_force_estimate``); with
    ``estimate`` ("pair" or "surface"), that estimate's own series."""
    return f"force_x_{body}" if estimate is None else f"{estimate}_force_x_{body}"


#: what each estimate is (solver.body_force)
FORCE_ESTIMATES = {
    "pair": "pair-pressure reaction on the body's dummy particles",
    "surface": "surface pressure integral over the body's wetted staircase",
}


def primary_force_estimate(scene, body: str) -> str:
    """The solver's own estimate (its integrator's ``body_force_estimate``), where the body has a
    surface to integrate over; the pair reaction otherwise."""
    return INTEGRATORS[scene.config.solver].body_force_estimate if body in scene.force_surfaces else "pair"


def force_series(scene) -> dict[str, tuple[str, str]]:
    """Series metadata (long_name, units) of the body forces a scene records."""
    out = {}
    for b in scene.force_groups:
        primary = primary_force_estimate(scene, b)
        out[force_series_name(b)] = (f"horizontal hydrodynamic force on the {b} per metre of span ({FORCE_ESTIMATES[primary]}, solver.body_force)", "N m-1")
        if b in scene.force_surfaces:
            for estimate, what in FORCE_ESTIMATES.items():
                out[force_series_name(b, estimate)] = (f"horizontal hydrodynamic force on the {b} per metre of span: {what} (solver.body_force)", "N m-1")
    return out


class Sampler:
    """Probe values and diagnostics of the current state."""

    def __init__(self, scene, integrator):
        self.scene = scene
        self.integrator = integrator
        self.nl = integrator.neighbours
        self.kernel = kernel_id(scene.config.kernel)
        self.h = scene.h
        self.z_low = scene.bounds[2]
        self.linear_probes = scene.config.probes.interpolation == "linear"
        # the pair force carries what the pressure term carried in the last evaluation: its pressure
        # and, with WCSPH's gradient correction, its renormalisation matrices
        corrected = integrator.force_correction() is not None
        self.force_moment = pair_force_moment(self.kernel, scene.config.resolution.h_over_dx, corrected) if scene.force_groups else 1.0
        self.paths = {m.group: m.path for m in scene.motions}

    def values(self, p: ParticleSet, t: float):
        pr = self.scene.probes
        volume = p.mass / p.rho
        xmin, zmin, ncx, ncz = self.nl.grid
        args = (p.x, p.z, volume, p.kind)
        grid = (self.nl.cell_start, xmin, zmin, ncx, ncz, self.nl.radius, self.kernel, self.h)
        top = float(p.z[p.kind == FLUID].max()) + 2.0 * self.h  # nothing above the support of the top particle
        elevation = gauge_elevations(pr.gauge_x, self.z_low, top, 0.25 * self.scene.dx, *args, *grid)
        pressure = interpolate(pr.pressure_x, pr.pressure_z, *args, p.p[None, :], *grid, self.linear_probes)[0]
        uw = interpolate(pr.velocity_x, pr.velocity_z, *args, np.vstack((p.u, p.w)), *grid, self.linear_probes)
        ke = fluid_kinetic_energy(p)
        pe = fluid_potential_energy(p, self.scene.gravity)
        series = {name: d.compute(p) for name, d in self.scene.diagnostics.items()}
        series.update(self.integrator.sampled_series())
        series.update(self.body_forces(p, t))
        return ke, pe, elevation, pressure, uw[0], uw[1], series

    def body_forces(self, p: ParticleSet, t: float) -> dict[str, float]:
        """The recorded bodies' horizontal forces (``force_series``); empty for a scene without one."""
        series = {}
        if not self.scene.force_groups:
            return series
        xmin, zmin, ncx, ncz = self.nl.grid
        pair_pressure = self.integrator.force_pressure()
        correction = self.integrator.force_correction()
        for body, group in self.scene.force_groups.items():
            forces = {"pair": group_force_x(p, group, pair_pressure, self.nl.start, self.nl.index, self.kernel, self.h, self.force_moment, correction)}
            surface = self.scene.force_surfaces.get(body)
            if surface is not None:
                path = self.paths.get(surface.group)
                moved = path.displacement(t) if path is not None else (0.0, 0.0)
                accelerating = path.acceleration(t) if path is not None else (0.0, 0.0)
                forces["surface"] = surface_force(surface, moved, accelerating, p, self.scene.rho0, self.scene.gravity, (self.nl.cell_start, xmin, zmin, ncx, ncz, self.nl.radius), self.h)[0]
                for estimate, value in forces.items():
                    series[force_series_name(body, estimate)] = value
            series[force_series_name(body)] = forces[primary_force_estimate(self.scene, body)]
        return series


def next_time_on_grid(t: float, interval: float) -> float:
    """The first multiple of ``interval`` after ``t`` (a time within 1e-9 intervals below a
    multiple counts as on it, so rounding never repeats a sample)."""
    return interval * (math.floor(t / interval + 1e-9) + 1)


#: fluid densities outside [DENSITY_BOUNDS] x rho0 mean a blown-up WCSPH run (a healthy one
#: stays within about 1%: c0 = 10 sqrt(g D) allows (g D / c0^2) = 1% at the bottom)
DENSITY_BOUNDS = (0.8, 1.25)


#: a step shorter than this fraction of the first one means the run has stalled. Healthy runs stay
#: far above it (an ISPH dam break's impact: ~0.1); an ISPH wave tank at d/dx = 40 crawled at
#: ~6e-4 of its first step for minutes, which the former 1e-4 let pass
DT_COLLAPSE_FRACTION = 1e-3


def check_health(p: ParticleSet, bounds, t: float, rho0: float):
    if not (np.isfinite(p.x).all() and np.isfinite(p.z).all() and np.isfinite(p.u).all() and np.isfinite(p.w).all() and np.isfinite(p.rho).all() and np.isfinite(p.p).all()):
        raise HealthError("non-finite particle state (NaN or Inf)")
    x0, x1, z0, z1 = bounds
    fluid = p.kind == FLUID
    lo, hi = DENSITY_BOUNDS
    rho = p.rho[fluid]
    if rho.size and (rho.min() < lo * rho0 or rho.max() > hi * rho0):
        raise HealthError(f"fluid density {rho.min():.4g} to {rho.max():.4g} kg/m^3 left [{lo:g}, {hi:g}] x rho0")
    out = fluid & ((p.x < x0) | (p.x > x1) | (p.z < z0) | (p.z > z1))
    if out.any():
        raise HealthError(f"{int(out.sum())} fluid particles escaped the domain")


def warm_up(scene) -> float:
    """Compile (or load from cache) every kernel on a small copy of the scene; returns seconds."""
    import copy

    t0 = time.perf_counter()
    small = copy.copy(scene)
    p = scene.particles
    take = np.unique(np.linspace(0, p.n - 1, min(p.n, 256)).astype(np.int64))
    fields = {k: getattr(p, k)[take].copy() for k in p.__dataclass_fields__}
    small.particles = ParticleSet(**fields)
    small.particles.pid = np.arange(take.shape[0], dtype=np.int64)
    integrator = make_integrator(small)
    integrator.step(0.0, 1e-9)
    Sampler(small, integrator).values(small.particles, 0.0)
    return time.perf_counter() - t0


def run(scene, writer, progress: Progress | None = None, checkpoint_every: float | None = None, resume: dict | None = None) -> RunSummary:
    """Run ``scene`` to its end time, streaming samples into ``writer`` (closed by the caller).

    ``checkpoint_every``: simulated seconds between checkpoints (next to ``writer.path``);
    ``resume``: a state from ``checkpoint.load`` to continue from.

    A resumed run's loop time is the checkpoint's (the loop time of the steps it holds) plus this
    segment's, so that time and steps count the same steps; the steps between the checkpoint and
    the interruption were recomputed, and their first computation is in neither. A checkpoint
    written before the loop time was saved gives NaN.
    """
    from . import checkpoint

    cfg = scene.config
    if resume is None:
        t, steps, wall_before = 0.0, 0, 0.0
    else:
        t, steps = float(resume["loop_t"]), int(resume["loop_steps"])
        wall_before = float(resume.get("loop_wall", math.nan))
    t_wall = time.perf_counter()
    try:
        compile_time = warm_up(scene)
    except KeyboardInterrupt:  # Ctrl-C while compiling: nothing new computed, the file says so
        return RunSummary("interrupted", t, steps, wall_before, time.perf_counter() - t_wall, scene.particles.n, 0)
    integrator = make_integrator(scene)
    t_end = cfg.time.end
    interval = cfg.time.probe_interval
    snap_interval = cfg.output.snapshot_interval
    status = "ok"
    if resume is None:
        dt, dt_first = 0.0, None
        next_sample, next_snapshot = 0.0, 0.0
        # the moving groups start where and as their paths do: at rest after a ramp, already at
        # full speed without one (the first evaluation must see that velocity, not zero)
        apply_motions(scene.particles, scene.motions, 0.0)
        integrator.neighbours.build(scene.particles)
    else:
        checkpoint.restore_particles(scene.particles, resume)
        integrator.restore_state(checkpoint.integrator_state(resume))
        dt = float(resume["loop_dt"])
        dt_first = float(resume["loop_dt_first"]) if np.isfinite(resume["loop_dt_first"]) else None
        next_sample, next_snapshot = float(resume["loop_next_sample"]), float(resume["loop_next_snapshot"])
    p = scene.particles
    next_checkpoint = next_time_on_grid(t, checkpoint_every) if checkpoint_every else math.inf
    sampler = Sampler(scene, integrator)
    if progress is not None:
        progress.start(t, steps)
    t_wall = time.perf_counter()
    try:
        while True:
            if t >= next_sample - 1e-12 or t >= t_end - 1e-12:
                check_health(p, scene.bounds, t, scene.rho0)
                writer.sample(t, steps, dt, *sampler.values(p, t))
                next_sample = next_time_on_grid(t, interval)
            if snap_interval is not None and t >= next_snapshot - 1e-12:
                writer.snapshot(t, p, integrator.snapshot_fields())
                next_snapshot = next_time_on_grid(t, snap_interval)
            if t >= t_end - 1e-12:
                break
            if t >= next_checkpoint - 1e-12:
                loop = dict(t=t, steps=steps, wall=wall_before + time.perf_counter() - t_wall, dt=dt, dt_first=np.nan if dt_first is None else dt_first, next_sample=next_sample, next_snapshot=next_snapshot)
                checkpoint.save(writer.path, writer, p, integrator, loop, cfg.to_json())
                next_checkpoint = next_time_on_grid(t, checkpoint_every)
            dt = integrator.step(t, min(t_end, next_sample))
            t += dt
            steps += 1
            if dt_first is None:
                dt_first = dt
            elif dt < DT_COLLAPSE_FRACTION * dt_first and t < t_end - 1e-9 and t < next_sample - 1e-9:
                raise HealthError(f"time step collapsed to {dt:.3g} s (started at {dt_first:.3g} s)")
            if progress is not None:
                progress.update(t, steps)
    except KeyboardInterrupt:
        status = "interrupted"
    except HealthError as exc:
        status = f"failed: {exc} at t = {t:.6g} s"
    wall = wall_before + time.perf_counter() - t_wall
    if progress is not None:
        progress.close(t, steps)
    return RunSummary(status, t, steps, wall, compile_time, p.n, integrator.neighbours.builds, integrator.correction_builds)
