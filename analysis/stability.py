"""The stability grid's table: did each stiff or extreme run complete, and how near did it come
to failing.

Each case of the study's ``stability`` settings sweeps one scene key (``sweep``) for each of its
solvers (``workflow/scripts/stability_scene.py`` writes the scenes; run files are named
``<case>_<solver>_<value>``). A run either completes (``status = ok``) or the solver's health check
stops it and writes why (non-finite state, a fluid density outside [0.8, 1.25] rho0, particles
leaving the domain, a collapsed time step, an unconverged pressure solve): that is the case's
stability limit, and the row keeps the reason and the time it happened.

How near a completed run came, where the scene gives a measure:
- WCSPH: the largest density deviation |rho/rho0 - 1| over the run (the weakly compressible
  assumption wants about 1%; the health check stops at -20% / +25%).
- ISPH: the most iterations a pressure solve took, and how many solves fell back to the plain
  operators.
- Energy: the largest fluid kinetic energy against an upper bound where one exists. For the dam
  break it is the potential energy the column can release, rho g a H (H - h_end) / 2 with h_end
  = a H / L the depth once the water is spread over the box floor; the box does no work and both
  solvers dissipate, so a healthy run stays below it (the compression energy a WCSPH run stores
  is of order (g H / c0^2) of it). Sharper, and for the same closed scenes: the largest gain of
  the mechanical energy (kinetic plus potential) over its initial value, against the same bound.
  It may only fall; a run that makes more than ``ENERGY_GAIN_TOLERANCE`` of the bound is not
  counted stable. A scene driven by a body whose force the run records (the swaying section)
  has a bound too: the work W(t) = -integral F dX the body has done on the fluid up to t. The
  fluid starts at rest in its lowest state, so its kinetic energy can never exceed W (the damping
  layers and viscosity only take energy away); a run whose kinetic energy exceeds W by more than
  ``WORK_TOLERANCE`` of the largest W is not counted stable. Reported, not judged: the largest
  excess of the mechanical energy over W (``mechanical_energy_excess_over_work``), and the same
  less what the damping layers, shifting and collision control did to it (the run's
  solver.energy_budget series): what the integration itself made beyond W
  (``integration_energy_excess_over_work``), both as shares of the largest W. The wave tank's
  paddle records no force, and its runs report none of these.
- A judged margin that applies to the run but could not be computed (a dam break without its
  energy series, a recorded body whose work on the fluid never became positive) is named in
  ``unjudged_margins``, and the run is not counted stable: a missing margin is not a pass.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from solver.energy_budget import TERMS as BUDGET_TERMS

from .outputs import write_csv


#: the largest mechanical-energy gain, as a share of the energy the column can release, that a
#: run may make and count as stable. WCSPH releases its compression (measured +0.10% at c0 = 20
#: sqrt(g H)); ISPH's projection gains 1-2.4% during the collapse (an accuracy matter, reported in
#: the column); the impact's blow-ups made 18% and more before they failed
ENERGY_GAIN_TOLERANCE = 0.05


#: (force, displacement) series of a driven body in a run file: it does work -F dX on the fluid
BODY_WORK_SERIES = (("force_x_section", "sway_displacement"),)

#: how far the kinetic energy may exceed the body's work, as a share of the largest work, and
#: count as stable: the work is a numerical estimate (the ISPH surface pressure integral and the pair
#: reaction give work within 0.6% of each other on the coarse sway; the trapezoid over 40 samples a
#: period is within 0.1%). Measured on the stability grid's sways (omega' = 1, T/dx = 5): KE at most
#: 0.19% of the largest W above W (ISPH, a/T = 0.1, in the first 0.01 s) and never above it in the
#: others; the large ISPH sway's blow-up (a/T = 0.5) exceeded it by 4.8 times the largest W
WORK_TOLERANCE = 0.05


def work_on_fluid(ds) -> np.ndarray | None:
    """The work the driven bodies have done on the fluid up to each sample (J/m): minus the
    trapezoidal integral of the recorded hydrodynamic force on the body over its displacement.
    None where the run records no body force and displacement."""
    present = [(f, x) for f, x in BODY_WORK_SERIES if f in ds and x in ds]
    if not present:
        return None
    work = np.zeros(ds.sizes["time"])
    for force_name, displacement_name in present:
        force, displacement = ds[force_name].values, ds[displacement_name].values
        work[1:] += np.cumsum(-0.5 * (force[1:] + force[:-1]) * np.diff(displacement))
    return work


def _dotted(document: dict, key: str):
    node = document
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(key)
        node = node[part]
    return node


def swept_keys(settings: dict) -> dict[str, str]:
    """case -> its one swept dotted scene key."""
    keys = {}
    for case, spec in (settings.get("cases") or {}).items():
        sweep = (spec or {}).get("sweep") or {}
        if len(sweep) != 1:
            raise ValueError(f"stability.cases.{case}.sweep must hold exactly one key; got {sorted(sweep)}")
        keys[case] = next(iter(sweep))
    return keys


def case_of(stem: str, solver: str, cases) -> str:
    """The case whose run name ``<case>_<solver>_<value>`` this is (the longest matching name)."""
    matches = [c for c in cases if stem.startswith(f"{c}_{solver}_")]
    if not matches:
        raise ValueError(f"run {stem!r} ({solver}) is not named <case>_<solver>_<value> for any case of the stability settings ({', '.join(cases) or 'none'})")
    return max(matches, key=len)


def energy_bound(scene: dict) -> float:
    """An upper bound of the fluid's kinetic energy per metre of span (J/m), NaN where the scene is
    driven and has none."""
    if scene.get("scene") != "dam_break":
        return float("nan")
    a, height, length = scene["column"]["width"], scene["column"]["height"], scene["box"]["length"]
    rho, g = scene["fluid"]["density"], scene["fluid"]["gravity"]
    h_end = a * height / length
    return 0.5 * rho * g * a * height * (height - h_end)


def stability_row(path, keys: dict[str, str]) -> dict:
    """One run's row; ``keys`` is ``swept_keys`` of the stability settings."""
    path = Path(path)
    with xr.open_dataset(path) as ds:
        attrs = dict(ds.attrs)
        scene = json.loads(attrs["scene_json"])
        solver = attrs["solver"]
        case = case_of(path.stem, solver, keys)
        parameter = keys[case]
        try:
            value = _dotted(scene, parameter)
        except KeyError:
            raise ValueError(f"{path}: the run's scene has no key {parameter!r}, the one stability.cases.{case} sweeps") from None
        status = str(attrs["status"])
        t = ds.time.values
        t_end = float(scene["time"]["end"])
        t_reached = float(t[-1]) if t.size else 0.0
        n_steps = int(attrs.get("n_steps", 0))
        ke_max = float(np.nanmax(ds.kinetic_energy.values)) if t.size else float("nan")
        bound = energy_bound(scene)
        if t.size and "potential_energy" in ds and np.isfinite(bound):
            energy = ds.kinetic_energy.values + ds.potential_energy.values
            gain = float(np.nanmax(energy - energy[0])) / bound
        else:
            gain = float("nan")
        work = work_on_fluid(ds) if t.size > 1 else None
        if work is not None and np.nanmax(work) > 0:
            work_max = float(np.nanmax(work))
            excess = float(np.nanmax(ds.kinetic_energy.values - work)) / work_max
            if "potential_energy" in ds:
                # the mechanical energy can exceed W only by what the solver makes: reported, not
                # judged (ISPH's small sway makes a share of W in its projection step and stays healthy)
                mechanical = ds.kinetic_energy.values + ds.potential_energy.values - ds.potential_energy.values[0]
                mechanical_excess = float(np.nanmax(mechanical - work)) / work_max
                # less what the damping layers, shifting and collision control did (solver.energy_budget):
                # what the integration itself made, which the layers' losses otherwise hide
                budget = sum((ds[name].values for name in BUDGET_TERMS if name in ds), np.zeros_like(work))
                integration_excess = float(np.nanmax(mechanical - work - budget)) / work_max
            else:
                mechanical_excess = integration_excess = float("nan")
        else:
            work_max = excess = mechanical_excess = integration_excess = float("nan")
        row = dict(
            case=case, parameter=parameter, value=float(value), solver=solver, run=path.stem,
            status=status, completed=status == "ok",
            failure=status.removeprefix("failed: ") if status.startswith("failed") else "",
            t_reached=t_reached, t_end=t_end, n_steps=n_steps,
            mean_time_step=t_reached / n_steps if n_steps else float("nan"),
            n_particles=int(attrs["n_particles"]),
            kinetic_energy_max=ke_max, kinetic_energy_bound=bound, kinetic_energy_over_bound=ke_max / bound,
            energy_gain_over_bound=gain,
            work_on_fluid_max=work_max, kinetic_energy_excess_over_work=excess, mechanical_energy_excess_over_work=mechanical_excess, integration_energy_excess_over_work=integration_excess,
            density_deviation_max=float(np.nanmax(ds.density_deviation_max.values)) if "density_deviation_max" in ds and t.size else float("nan"),
            ppe_iterations_max=float(np.nanmax(ds.ppe_iterations.values)) if "ppe_iterations" in ds and t.size else float("nan"),
            ppe_fallbacks=float(ds.ppe_fallbacks.values[-1]) if "ppe_fallbacks" in ds and t.size else float("nan"),
            wall_time_loop_s=float(attrs["wall_time_loop_s"]),
        )
        applies = {"kinetic_energy_over_bound": np.isfinite(bound), "energy_gain_over_bound": np.isfinite(bound), "kinetic_energy_excess_over_work": work is not None}
        row["unjudged_margins"] = " ".join(name for name, judged in applies.items() if judged and not np.isfinite(row[name]))
    row["stable"] = bool(
        row["completed"]
        and not row["unjudged_margins"]
        and not row["kinetic_energy_over_bound"] > 1.0
        and not row["energy_gain_over_bound"] > ENERGY_GAIN_TOLERANCE
        and not row["kinetic_energy_excess_over_work"] > WORK_TOLERANCE
    )
    return row


def stability_table(runs, settings: dict) -> pd.DataFrame:
    keys = swept_keys(settings)
    table = pd.DataFrame([stability_row(r, keys) for r in runs])
    return table.sort_values(["case", "solver", "value"], ignore_index=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.stability", description="The stability grid: completion or failure of each stiff or extreme run, and its margins (density deviation, pressure-solve iterations, kinetic energy and mechanical-energy gain against the releasable energy, a driven body's kinetic energy against the work it did); one CSV row per run.")
    parser.add_argument("runs", nargs="+", type=Path, help="netCDF outputs of the stability grid's runs")
    parser.add_argument("--settings", required=True, help="the study configuration's stability section, as JSON")
    parser.add_argument("-o", "--output", type=Path, required=True, help="CSV table to write")
    args = parser.parse_args(argv)
    try:
        table = stability_table(args.runs, json.loads(args.settings))
    except (ValueError, KeyError, OSError) as exc:
        raise SystemExit(f"error: {exc}")
    write_csv(table, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
