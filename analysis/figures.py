"""Figures of the study (reads netCDF only; knows nothing of particles or numba)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from analysis.outputs import save_figure, write_csv  # noqa: E402


STYLE = {"wcsph": dict(color="tab:blue"), "isph": dict(color="tab:red")}


def _solver(ds) -> str:
    return ds.attrs["solver"]


def foundation(still: list[Path], slosh: list[Path], dam: list[Path], out: Path) -> None:
    """Three panels, one line per run (solver): hydrostatics, sloshing signal, dam-break front."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for k, path in enumerate(still):
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["scene_json"])
            rho, g = cfg["fluid"]["density"], cfg["fluid"]["gravity"]
            z = ds.pressure_probe_z.values
            if k == 0:
                zz = np.linspace(-cfg["tank"]["depth"], 0, 50)
                axes[0].plot(rho * g * -zz, zz, "k-", lw=0.8, label=r"$\rho g |z|$")
            axes[0].plot(ds.pressure.isel(time=-1).values, z, "o", label=f"{_solver(ds)}, t = {float(ds.time[-1]):g} s", **STYLE[_solver(ds)], mfc="none" if k else None)
    axes[0].set(xlabel="pressure (Pa)", ylabel="z (m)", title="still_water")
    axes[0].legend(fontsize=8)
    for k, path in enumerate(slosh):
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["scene_json"])
            L, d, a = cfg["tank"]["length"], cfg["tank"]["depth"], cfg["wave"]["amplitude"]
            kw = cfg["wave"]["mode"] * math.pi / L
            omega = math.sqrt(cfg["fluid"]["gravity"] * kw * math.tanh(kw * d))
            t = ds.time.values
            signal = ds.elevation.isel(gauge=0).values - ds.elevation.isel(gauge=1).values
            if k == 0:
                x0, x1 = float(ds.gauge_x[0]), float(ds.gauge_x[1])
                amp = a * (math.cos(kw * x0) - math.cos(kw * x1))
                shape = -np.sin(omega * t) if cfg["wave"]["start"] == "velocity" else np.cos(omega * t)
                axes[1].plot(t, amp * shape * 1e3, "k--", lw=0.8, label="linear theory")
            axes[1].plot(t, signal * 1e3, label=_solver(ds), **STYLE[_solver(ds)])
    axes[1].set(xlabel="t (s)", ylabel="gauge difference (mm)", title="standing_wave")
    axes[1].legend(fontsize=8)
    for k, path in enumerate(dam):
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["scene_json"])
            a, H, g = cfg["column"]["width"], cfg["column"]["height"], cfg["fluid"]["gravity"]
            T = ds.time.values * math.sqrt(2 * g / a)
            if k == 0:
                axes[2].plot(T, 1 + 2 * math.sqrt(g * H) * ds.time.values / a, "k--", lw=0.8, label="Ritter (upper bound)")
            axes[2].plot(T, ds.front_position.values / a, label=f"{_solver(ds)} front", **STYLE[_solver(ds)])
            axes[2].set(ylim=(0, cfg["box"]["length"] / a + 0.5))
    axes[2].set(xlabel=r"$t\sqrt{2g/a}$", ylabel="front / a", title="dam_break")
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out)


def accuracy_table(still: list[Path], slosh: list[Path], out: Path) -> None:
    """Error against run time per solver: hydrostatic pressure and sloshing period (CSV)."""
    import pandas as pd

    from .oscillation import fit_damped_oscillation

    rows = []
    for path in still:
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["scene_json"])
            ratio = ds.pressure.isel(time=-1).values / (cfg["fluid"]["density"] * cfg["fluid"]["gravity"] * -ds.pressure_probe_z.values)
            rows.append(dict(scene="still_water", solver=_solver(ds), quantity="max |p / (rho g |z|) - 1|", value=float(np.max(np.abs(ratio - 1))), reference="hydrostatics", wall_time_s=ds.attrs["wall_time_loop_s"], n_particles=int(ds.attrs["n_particles"]), steps=int(ds.attrs["n_steps"])))
    for path in slosh:
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["scene_json"])
            L, d = cfg["tank"]["length"], cfg["tank"]["depth"]
            kw = cfg["wave"]["mode"] * math.pi / L
            period = 2 * math.pi / math.sqrt(cfg["fluid"]["gravity"] * kw * math.tanh(kw * d))
            signal = ds.elevation.isel(gauge=0).values - ds.elevation.isel(gauge=1).values
            fit = fit_damped_oscillation(ds.time.values, signal)
            common = dict(scene="standing_wave", solver=_solver(ds), reference="omega^2 = g k tanh(kd)", wall_time_s=ds.attrs["wall_time_loop_s"], n_particles=int(ds.attrs["n_particles"]), steps=int(ds.attrs["n_steps"]))
            # the damped period 2 pi / omega of the fit against inviscid theory: the undamped one,
            # 2 pi / hypot(omega, gamma), is shorter by 1.2e-5 at 3% decay per period and 9.5e-4
            # at 24% (WCSPH's quartic), a tenth of a point at most on the error
            rows.append(dict(quantity="period / linear - 1", value=fit.period / period - 1, **common))
            rows.append(dict(quantity="amplitude decay per period", value=fit.decay_per_period, **common))
    write_csv(pd.DataFrame(rows), out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.figures")
    sub = parser.add_subparsers(dest="figure", required=True)
    f = sub.add_parser("foundation", help="still water, sloshing and dam-break summary figure")
    t = sub.add_parser("accuracy", help="error against run time of the foundation scenes (CSV)")
    for p in (f, t):
        p.add_argument("--still", type=Path, nargs="+", required=True)
        p.add_argument("--slosh", type=Path, nargs="+", required=True)
        p.add_argument("-o", "--output", type=Path, required=True)
    f.add_argument("--dam", type=Path, nargs="+", required=True)
    args = parser.parse_args(argv)
    inputs = [*args.still, *args.slosh, *getattr(args, "dam", [])]
    for path in inputs:
        if not path.exists():
            print(f"error: input file {str(path)!r} does not exist", file=sys.stderr)
            return 2
    if args.figure == "foundation":
        foundation(args.still, args.slosh, args.dam, args.output)
    else:
        accuracy_table(args.still, args.slosh, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
