"""Sway study figure: added mass, damping and radiated wave against frequency, SPH against linear
potential flow (and, for Vugts' semicircle, against his experiments and his deep-water theory).

Input: the CSV of ``python -m analysis.sway_comparison`` over the runs of one grid (one geometry:
the shape, beam, draft and depth are read back from the runs and must agree). Three panels against
Vugts' omega' = omega sqrt(B / (2 g)): a22 / (rho A), b22 / (rho A) sqrt(B / (2 g)) with A the
immersed area, and the radiated wave amplitude over the sway amplitude (curve: far field; the
table's theory value is at the gauge, evanescent modes included, which differs by under 1% half a
wavelength out). The curves are ``analysis.sway_comparison.potential_flow`` at the runs' depth;
markers are runs, by method, with the sway amplitude a/T in the legend. With ``--ensemble`` (the
CSV of ``python -m analysis.sway_ensemble``), a bar at each ensemble's grid point spans its
members' minimum to maximum, and a grid point with failed members is labelled with how many.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.outputs import save_figure  # noqa: E402
from analysis.radiation import dimensional_omega, nondimensional  # noqa: E402
from analysis.sway_comparison import immersed_area, potential_flow, vugts_semicircle  # noqa: E402
from analysis.wave_figures import styles  # noqa: E402

CURVE_POINTS = 40
PANELS = [("a22_prime", "$a_{22} / (\\rho A)$"), ("b22_prime", "$b_{22} / (\\rho A) \\sqrt{B / 2g}$"), ("radiated_amplitude_ratio", "radiated wave $|\\eta| / a$")]


def theory_curves(shape, omega_prime, beam, draft, depth):
    a, b, r = [], [], []
    area = immersed_area(shape, beam, draft)
    for wp in omega_prime:
        omega = float(dimensional_omega(wp, beam))
        c = potential_flow(shape, omega, beam, draft, depth)
        _, ap, bp = nondimensional(omega, c.added_mass, c.damping, beam, area)
        a.append(float(ap))
        b.append(float(bp))
        r.append(abs(c.radiated_amplitude()) * omega)
    return {"a22_prime": np.array(a), "b22_prime": np.array(b), "radiated_amplitude_ratio": np.array(r)}


#: what tells two runs of one method apart in a grid: their amplitude and their resolution
RUN_KEYS = ["method", "amplitude_over_draft", "draft_over_dx"]


def run_label(method: str, amplitude: float, resolution: float, resolutions: int) -> str:
    return f"{method}, a/T = {amplitude:g}" + (f", T/dx = {resolution:g}" if resolutions > 1 else "")


def ensemble_bars(ax, ensemble: pd.DataFrame, column: str, style: dict) -> None:
    """Min-to-max bars of each ensemble grid point, one set per method, amplitude and resolution
    (each set shifted a little along omega' so that sets at one frequency do not hide each
    other); failed members counted in a label."""
    groups = list(ensemble.groupby(RUN_KEYS, sort=True))
    span = float(ensemble.omega_prime.max() - ensemble.omega_prime.min()) or 1.0
    resolutions = ensemble.draft_over_dx.nunique()
    for k, ((method, amp, res), t) in enumerate(groups):
        color = style[method]["color"]
        n = int(t.n_members.max())
        x = t.omega_prime + 0.01 * span * (k - 0.5 * (len(groups) - 1))
        ax.vlines(x, t[f"{column}_min"], t[f"{column}_max"], color=color, lw=3, alpha=0.35, label=f"{run_label(method, amp, res, resolutions)}: range over {n} seeds")
        for xi, (_, row) in zip(x[t.n_failed > 0], t[t.n_failed > 0].iterrows()):
            y = row[f"{column}_max"] if np.isfinite(row[f"{column}_max"]) else ax.get_ylim()[1]
            ax.annotate(f"{row.n_failed:.0f}/{row.n_members:.0f} failed", (xi, y), textcoords="offset points", xytext=(3, 4), fontsize=7, color=color)


def figure(table: pd.DataFrame, shape: str, beam: float, draft: float, depth: float, out: Path, ensemble: pd.DataFrame | None = None):
    span = table.omega_prime
    wp = np.linspace(max(0.1, 0.8 * span.min()), 1.15 * span.max(), CURVE_POINTS)
    curves = theory_curves(shape, wp, beam, draft, depth)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    style = styles(table.method.unique())  # main() checks the ensemble's methods are the table's
    for ax, (column, label) in zip(axes, PANELS):
        ax.plot(wp, curves[column], "k-", lw=1.2, label=f"linear potential flow, h/T = {depth / draft:g}")
        if shape == "semicircle" and column != "radiated_amplitude_ratio":
            for kind, marker, text in (("potential_flow", "--", "Vugts (1968) theory, deep water"), ("experiment", "s", "Vugts (1968) experiment")):
                ref = vugts_semicircle(kind)
                ref = ref[(ref.quantity == column) & (ref.omega_prime <= wp[-1])]
                ax.plot(ref.omega_prime, ref.value, marker, color="0.45", ms=4, lw=1.0, mfc="none", label=text)
        resolutions = sorted(table.draft_over_dx.unique())
        for (method, amp, res), t in table.groupby(RUN_KEYS):
            st = style[method]
            filled = amp == table.amplitude_over_draft.min()
            size = 5.0 + 2.5 * resolutions.index(res)  # finer runs, larger markers
            ax.plot(t.omega_prime, t[column], ls="none", marker=st["marker"], ms=size, color=st["color"], mfc=st["color"] if filled else "none", label=run_label(method, amp, res, len(resolutions)))
        if ensemble is not None:
            ensemble_bars(ax, ensemble, column, style)
        ax.set_xlabel("$\\omega \\sqrt{B / 2g}$")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()  # below the panels: inside, it hides runs
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    title = f"rectangle, B/T = {beam / draft:g}" if shape == "rectangle" else "semicircle, R = B/2 = T"
    fig.suptitle(f"Forced sway of a {title}, h/T = {depth / draft:g}")
    fig.tight_layout(rect=(0.0, 0.02 + 0.05 * -(-len(labels) // 3), 1.0, 1.0))
    save_figure(fig, out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.sway_figures", description="Figure of a sway study grid against potential flow (and Vugts' experiments for the semicircle).")
    parser.add_argument("table", type=Path, help="CSV of python -m analysis.sway_comparison")
    parser.add_argument("--ensemble", type=Path, help="CSV of python -m analysis.sway_ensemble for the same grid: min-max bars")
    parser.add_argument("-o", "--output", type=Path, required=True, help="figure to write (PNG)")
    args = parser.parse_args(argv)
    table = pd.read_csv(args.table)
    ensemble = pd.read_csv(args.ensemble) if args.ensemble else None
    if "shape" not in table:
        table["shape"] = "rectangle"
    geometry = table[["shape", "beam", "draft", "depth"]].drop_duplicates()
    if len(geometry) != 1:
        raise SystemExit(f"error: {args.table}: the runs have {len(geometry)} different section geometries; plot one at a time")
    shape = str(geometry.iloc[0]["shape"])
    beam, draft, depth = (float(geometry.iloc[0][c]) for c in ("beam", "draft", "depth"))
    if ensemble is not None and not ensemble.empty and set(zip(ensemble["shape"], ensemble.method)) - set(zip(table["shape"], table.method)):
        raise SystemExit(f"error: {args.ensemble}: its ensembles are not of the grid in {args.table} (another shape or method); give the ensemble table of the same grid")
    figure(table, shape, beam, draft, depth, args.output, ensemble)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
