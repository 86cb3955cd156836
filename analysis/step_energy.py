"""Step-by-step energy record of a run: where, in time and by step, a scene's integration makes or
loses mechanical energy.

A run file samples the energy budget at the probe interval (solver.energy_budget,
analysis.stability); this record takes it at every time step, which is what it takes to tell a
source that acts per step (the same energy each step, whatever the step) from one that acts per
unit time (an O(dt^p) time-stepping error). Each step of the scene's own time loop (steps split at
the sample times exactly as ``python -m solver run`` splits them) gives one row:

- ``mechanical_energy_change``: the fluid's kinetic plus potential energy after the step less before;
- ``work_on_fluid``: the work a driven body did on the fluid in the step, -F dX by the trapezoid
  rule on the body's recorded force (the run's primary estimate, solver.timeloop) and its
  prescribed displacement; 0 for a scene without one;
- ``budget_change``: what the damping layers, shifting and collision control did (their sum);
- ``integration_excess``: the first less the other two, what the time step itself made;
- ``surface_flag_changes`` (ISPH): fluid particles whose free-surface flag, the pressure solve's
  Dirichlet rows, differs from the previous step's, matched by particle identity; a WCSPH run
  detects no surface and has no such column;
- ``pressure_work`` and its split (ISPH; ``analysis.pressure_work``): the projection pressure's work
  on the fluid, the parts of it done on the divergence the solve leaves and on the surface rows,
  and the summation-by-parts defect (with its still-water hydrostatic part), whose excess over
  ``work_on_fluid`` is an error of the spatial operators, not of the step.

``python -m analysis.step_energy SCENE [--set key=value ...] -o RECORD.csv`` writes the record and
prints the integration's excess at each whole second, its mean per step, and its correlation with
the surface-flag changes.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from .outputs import write_csv

COLUMNS = {
    "time": "s",
    "dt": "s",
    "mechanical_energy_change": "J m-1",
    "work_on_fluid": "J m-1",
    "budget_change": "J m-1",
    "integration_excess": "J m-1",
}


def _mechanical_energy(particles, gravity: float) -> float:
    from solver.energy_budget import fluid_kinetic_energy, fluid_potential_energy

    return fluid_kinetic_energy(particles) + fluid_potential_energy(particles, gravity)


def _driven_body(scene):
    """(force series name, motion path) of the scene's one driven body with a recorded force, or None."""
    from solver.timeloop import force_series_name

    paths = {m.group: m.path for m in scene.motions}
    driven = [(body, paths[group]) for body, group in scene.force_groups.items() if group in paths]
    if not driven:
        return None
    if len(driven) > 1:
        raise ValueError(f"the scene drives {len(driven)} bodies with recorded forces ({', '.join(b for b, _ in driven)}); the record handles one")
    body, path = driven[0]
    return force_series_name(body), path


def step_energy_record(scene, t_end: float | None = None) -> pd.DataFrame:
    """Run ``scene`` (built, at its initial state) to ``t_end`` (default: its end time) and return
    one row per step. The scene's particles are left at the final state."""
    from solver.integrators import make_integrator
    from solver.timeloop import Sampler, check_health, next_time_on_grid

    cfg = scene.config
    t_end = cfg.time.end if t_end is None else t_end
    interval = cfg.time.probe_interval
    integrator = make_integrator(scene)
    p = scene.particles
    integrator.neighbours.build(p)
    sampler = Sampler(scene, integrator)
    body = _driven_body(scene)
    flags = hasattr(integrator, "surface")
    g = scene.gravity

    def force_and_displacement(t):
        if body is None:
            return 0.0, 0.0
        name, path = body
        return sampler.body_forces(p, t)[name], path.displacement(t)[0]

    force, x_body = force_and_displacement(0.0)
    energy = _mechanical_energy(p, g)
    previous_flags = np.zeros(p.n, dtype=np.int8)
    split = {}
    if hasattr(integrator, "projection_observer"):
        from .pressure_work import pressure_work_split

        # the still surface: z = 0 in every scene but the dam break, whose column stands to its
        # height (the top particles' cell edge is that only where the run starts flat; a standing
        # wave started from its surface shape would put it an amplitude high)
        column = getattr(scene.config, "column", None)
        reference_level = float(column.height) if column is not None else 0.0

        def observe(volume, dt, divergence_l):
            nl = integrator.neighbours
            split.update(pressure_work_split(
                p.x, p.z, p.mass, volume, p.kind, integrator.surface, nl.start, nl.index, integrator.kernel, integrator.h,
                integrator.rho0, g, dt, p.p, integrator.us, integrator.ws, p.u, p.w, integrator.u_old, integrator.w_old,
                (integrator.lxx, integrator.lxz, integrator.lzz), divergence_l, reference_level))

        integrator.projection_observer = observe
    rows = []
    t = 0.0
    while t < t_end - 1e-12:
        next_sample = next_time_on_grid(t, interval)
        budget_before = sum(integrator.budget.totals.values())
        dt = integrator.step(t, min(t_end, next_sample))
        t += dt
        check_health(p, scene.bounds, t, scene.rho0)
        new_force, new_x = force_and_displacement(t)
        work = -0.5 * (force + new_force) * (new_x - x_body)
        force, x_body = new_force, new_x
        new_energy = _mechanical_energy(p, g)
        budget = sum(integrator.budget.totals.values()) - budget_before
        row = {"time": t, "dt": dt, "mechanical_energy_change": new_energy - energy, "work_on_fluid": work, "budget_change": budget, "integration_excess": new_energy - energy - work - budget}
        energy = new_energy
        if flags:
            by_identity = np.zeros(p.n, dtype=np.int8)
            by_identity[p.pid] = integrator.surface
            row["surface_flag_changes"] = int(np.count_nonzero(by_identity != previous_flags))
            previous_flags = by_identity
        row.update(split)
        rows.append(row)
    return pd.DataFrame(rows)


def summary_lines(record: pd.DataFrame) -> list[str]:
    """The integration's excess at each whole second (cumulative) and per step over that second."""
    t = record["time"].to_numpy()
    excess = record["integration_excess"].to_numpy()
    cumulative = np.cumsum(excess)
    lines = [f"{len(t)} steps to t = {t[-1]:.4g} s; work on the fluid {record['work_on_fluid'].sum():.4g} J/m; integration's excess {cumulative[-1]:+.4g} J/m"]
    for second in range(int(math.ceil(t[-1] - 1e-9))):
        within = (t > second) & (t <= second + 1 + 1e-9)
        if not within.any():
            continue
        line = f"t = {second}-{second + 1} s: excess to its end {cumulative[within][-1]:+.4g} J/m, per step {excess[within].mean():+.3g} +- {excess[within].std():.2g} J/m, {100 * (excess[within] > 0).mean():.0f}% of steps positive"
        if "surface_flag_changes" in record:
            line += f", surface-flag changes per step {record['surface_flag_changes'].to_numpy()[within].mean():.3g}"
        lines.append(line)
    if "surface_flag_changes" in record and len(t) > 2:
        changes = record["surface_flag_changes"].to_numpy()[1:]  # the first step flags the initial surface
        if changes.std() > 0 and excess[1:].std() > 0:
            lines.append(f"correlation of the per-step excess with the surface-flag changes: {np.corrcoef(excess[1:], changes)[0, 1]:+.3f}")
    if "pressure_work" in record:
        total = record.sum()
        lines.append(
            f"pressure work to the end {total['pressure_work']:+.4g} J/m: on the divergence left {total['pressure_work_on_divergence']:+.4g}, "
            f"on the surface rows {total['pressure_work_on_surface_rows']:+.4g}, summation-by-parts defect {total['pressure_work_defect']:+.4g} "
            f"(less the body's work {total['pressure_work_defect'] - total['work_on_fluid']:+.4g}; its still-water hydrostatic part {total['pressure_work_defect_hydrostatic']:+.4g}, "
            f"of which against the kernel sum's error {total['pressure_work_defect_hydrostatic_kernel_sum']:+.4g}, the support's variation "
            f"{total['pressure_work_defect_hydrostatic_support_variation']:+.4g}, the walls' velocity {total['pressure_work_defect_hydrostatic_wall_velocity']:+.4g})")
    return lines


def main(argv=None) -> int:
    from solver.config import ConfigError
    from solver.errors import HealthError
    from solver.scenes import build_scene, load_config

    parser = argparse.ArgumentParser(prog="python -m analysis.step_energy", description="Run a scene and record, at every time step, the fluid's mechanical-energy change, the work a driven body did, the energy budget's terms and what the integration itself made; one CSV row per step.")
    parser.add_argument("scene", help="scene YAML file or built-in scene name")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help="override a scene key (repeatable)")
    parser.add_argument("--until", type=float, default=None, help="stop at this simulated time [s] (default: the scene's end)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="CSV record to write")
    args = parser.parse_args(argv)
    if args.until is not None and not args.until > 0:
        print(f"error: --until must be a positive time in seconds, got {args.until}", file=sys.stderr)
        return 2
    try:
        scene = build_scene(load_config(args.scene, args.overrides))
        record = step_energy_record(scene, args.until)
    except (ConfigError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except HealthError as exc:
        print(f"error: the run failed ({exc}); no record written", file=sys.stderr)
        return 3
    write_csv(record, args.output)
    print("\n".join(summary_lines(record)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
