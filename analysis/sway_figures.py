"""Sway study figure: added mass, damping and radiated wave against frequency, SPH against the
rectangle's linear potential flow.

Input: the CSV of ``python -m analysis.radiation`` over the runs of the grid (one geometry: the
beam, draft and depth are read back from the runs and must agree). Three panels against Vugts'
omega' = omega sqrt(B / (2 g)): a22 / (rho B T), b22 / (rho B T) sqrt(B / (2 g)), and the radiated
wave amplitude over the sway amplitude (curve: far field; the table's theory value is at the gauge,
evanescent modes included, which differs by under 1% half a wavelength out). The curves are ``analysis.radiation.rectangle_sway_coefficients``;
markers are runs, by method, with the sway amplitude a/T in the legend.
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
from analysis.radiation import dimensional_omega, nondimensional, rectangle_sway_coefficients  # noqa: E402
from analysis.wave_figures import styles  # noqa: E402

CURVE_POINTS = 60
CURVE_MODES = 200  # three to four digits (analysis.radiation), far finer than any SPH error


def theory_curves(omega_prime, beam, draft, depth):
    a, b, r = [], [], []
    for wp in omega_prime:
        omega = float(dimensional_omega(wp, beam))
        c = rectangle_sway_coefficients(omega, beam, draft, depth, modes=CURVE_MODES)
        _, ap, bp = nondimensional(omega, c.added_mass, c.damping, beam, beam * draft)
        a.append(float(ap))
        b.append(float(bp))
        r.append(abs(c.radiated_amplitude()) * omega)
    return np.array(a), np.array(b), np.array(r)


def figure(table: pd.DataFrame, beam: float, draft: float, depth: float, out: Path):
    span = table.omega_prime
    wp = np.linspace(max(0.1, 0.8 * span.min()), 1.15 * span.max(), CURVE_POINTS)
    a_curve, b_curve, r_curve = theory_curves(wp, beam, draft, depth)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    panels = [("a22_prime", a_curve, "$a_{22} / (\\rho B T)$"), ("b22_prime", b_curve, "$b_{22} / (\\rho B T) \\sqrt{B / 2g}$"), ("radiated_amplitude_ratio", r_curve, "radiated wave $|\\eta| / a$")]
    style = styles(table.method.unique())
    for ax, (column, curve, label) in zip(axes, panels):
        ax.plot(wp, curve, "k-", lw=1.2, label="linear potential flow")
        for (method, amp), t in table.groupby(["method", "amplitude_over_draft"]):
            st = style[method]
            filled = amp == table.amplitude_over_draft.min()
            ax.plot(t.omega_prime, t[column], ls="none", marker=st["marker"], color=st["color"], mfc=st["color"] if filled else "none", label=f"{method}, a/T = {amp:g}")
        ax.set_xlabel("$\\omega \\sqrt{B / 2g}$")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Forced sway of a rectangle, B/T = {beam / draft:g}, h/T = {depth / draft:g}")
    fig.tight_layout()
    save_figure(fig, out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.sway_figures", description="Figure of the sway study against potential flow.")
    parser.add_argument("table", type=Path, help="CSV of python -m analysis.radiation")
    parser.add_argument("-o", "--output", type=Path, required=True, help="figure to write (PNG)")
    args = parser.parse_args(argv)
    table = pd.read_csv(args.table)
    geometry = table[["beam", "draft", "depth"]].drop_duplicates()
    if len(geometry) != 1:
        raise SystemExit(f"error: {args.table}: the runs have {len(geometry)} different section geometries; plot one at a time")
    beam, draft, depth = (float(v) for v in geometry.iloc[0])
    figure(table, beam, draft, depth, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
