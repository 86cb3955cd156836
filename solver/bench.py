"""Throughput benchmark: particle-steps per second of the solvers, and scaling with size.

The workload is the dam_break scene (a collapsing column: real motion, neighbour-list rebuilds,
free surface) at particle spacings chosen to give about the requested particle counts. Timing
covers whole time steps (both rate evaluations, list rebuilds, integration), after a warm-up.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time

import numba
import numpy as np

from .integrators import make_integrator
from .library_threads import capped_environment, library_thread_cap, openmp_wait_policy
from .scenes import build_scene, load_config


#: benchmarked variants: name -> scene overrides
VARIANTS = {
    "wcsph": ["solver=wcsph"],  # the scene default: the pressure term's kernel gradient correction on
    # without the correction: one neighbour pass fewer per evaluation (the "wcsph" line before 2026-12-23)
    "wcsph_plain": ["solver=wcsph", "wcsph.gradient_correction=false"],
    # the correction with its matrices rebuilt at every evaluation (as it was made the default)
    "wcsph_every_l": ["solver=wcsph", "wcsph.correction_refresh=0"],
    "isph": ["solver=isph"],
}


def _on_the_column_lattice(dx: float) -> float:
    """The spacing nearest ``dx`` that divides the column's 0.25 m (and so its 0.5 m and the
    box's 1.25 m): the scene refuses lengths off the lattice."""
    return 0.25 / max(4, round(0.25 / dx))


def _scene(n_target: int, solver: str):
    # fluid column 0.25 m x 0.5 m in a 1.25 m box: total count ~ fluid + 3 wall layers
    dx = _on_the_column_lattice(math.sqrt(0.125 / n_target))
    for _ in range(3):
        scene = build_scene(load_config("dam_break", [*VARIANTS[solver], f"resolution.dx={dx!r}"]))
        dx = _on_the_column_lattice(dx * math.sqrt(scene.particles.n / n_target))
    return build_scene(load_config("dam_break", [*VARIANTS[solver], f"resolution.dx={dx!r}"]))


def measure(n_target: int, threads: int, steps: int | None, solver: str = "wcsph", repeats: int = 1) -> dict:
    """Throughput of ``steps`` whole time steps, timed ``repeats`` times in a row on the same run:
    the row's rate is the fastest repeat's (a shared machine only ever slows a run down), and
    ``wall_s_repeats`` keeps every repeat's time, so the scatter is on record."""
    numba.set_num_threads(threads)
    scene = _scene(n_target, solver)
    integrator = make_integrator(scene)
    n = scene.particles.n
    steps = steps or (max(5, int(1e5 / n)) if solver == "isph" else max(10, int(2e6 / n)))
    t = 0.0
    for _ in range(3):  # warm-up: compilation and first list build are not throughput
        t += integrator.step(t, 1.0)
    ppe0 = getattr(integrator, "ppe_seconds", 0.0)
    l_builds0 = integrator.correction_builds
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            t += integrator.step(t, 1.0)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    rate = n * steps / wall
    return {
        "solver": solver,
        "n_particles": n,
        "threads": threads,
        "steps": steps,
        "repeats": repeats,
        "wall_s": wall,
        "wall_s_repeats": walls,
        "particle_steps_per_s": rate,
        "evaluations_per_step": integrator.evaluations_per_step,
        "particle_evaluations_per_s": rate * integrator.evaluations_per_step,
        "seconds_per_step": wall / steps,
        "ppe_fraction": (getattr(integrator, "ppe_seconds", 0.0) - ppe0) / wall,
        # WCSPH's kept renormalisation matrices: the share of evaluations that rebuilt them, which
        # depends on how fast the particles move (the column starts at rest); None without
        "correction_builds_per_evaluation": (integrator.correction_builds - l_builds0) / (repeats * steps * integrator.evaluations_per_step) if l_builds0 is not None else None,
        # the OpenBLAS / OpenMP pool ISPH's pressure solve ran on (None: every core)
        "library_threads": library_thread_cap(),
        "openmp_wait_policy": openmp_wait_policy(),
    }


def _print(row: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(row), flush=True)
    elif "cost_exponent" in row:
        print(f"{row['solver']:15s} threads {row['threads']}: cost per step ~ N^{row['cost_exponent']:.3f}", flush=True)
    else:
        extra = f"  {1e3 * row['seconds_per_step']:8.1f} ms/step, PPE {100 * row['ppe_fraction']:4.1f}%" if row["solver"] == "isph" else ""
        if row.get("correction_builds_per_evaluation") is not None:
            extra += f"  (L rebuilt at {100 * row['correction_builds_per_evaluation']:.0f}% of evaluations)"
        print(f"{row['solver']:15s} N = {row['n_particles']:7d}  threads {row['threads']}  "
              f"{row['particle_steps_per_s'] / 1e6:6.3f} M particle-steps/s  "
              f"{row['particle_evaluations_per_s'] / 1e6:6.3f} M evaluations/s{extra}{_spread(row)}", flush=True)


def _spread(row: dict) -> str:
    walls = row.get("wall_s_repeats", [])
    if len(walls) < 2:
        return ""
    return f"  [best of {len(walls)}; slowest {100 * (max(walls) / min(walls) - 1):.0f}% slower]"


def main_per_thread_count(args) -> int:
    """Each thread count in a child ``python -m solver bench --threads N --json`` whose library
    pools are capped at N where the environment sets none; its lines are passed on as they come."""
    threads = args.threads or sorted({1, numba.config.NUMBA_NUM_THREADS})
    for th in threads:
        command = [sys.executable, "-m", "solver", "bench", "--json", "--threads", str(th),
                   "--sizes", *map(str, args.sizes), "--solvers", *args.solvers]
        if args.steps is not None:
            command += ["--steps", str(args.steps)]
        command += ["--repeats", str(args.repeats)]
        with subprocess.Popen(command, env=capped_environment(th), stdout=subprocess.PIPE, text=True) as child:
            for line in child.stdout:
                _print(json.loads(line), args.json)
        if child.returncode != 0:
            return child.returncode
    return 0


def main(args) -> int:
    threads = args.threads or sorted({1, numba.config.NUMBA_NUM_THREADS})
    rows = []
    for solver in args.solvers:
        for th in threads:
            for size in args.sizes:
                row = measure(size, th, args.steps, solver, args.repeats)
                rows.append(row)
                _print(row, args.json)
    for solver in args.solvers:
        for th in threads:
            sel = [r for r in rows if r["threads"] == th and r["solver"] == solver]
            if len(sel) >= 2:
                n = np.array([r["n_particles"] for r in sel], dtype=float)
                cost = np.array([r["seconds_per_step"] for r in sel])
                exponent = float(np.polyfit(np.log(n), np.log(cost), 1)[0])
                _print({"solver": solver, "threads": th, "cost_exponent": exponent}, args.json)
    return 0
