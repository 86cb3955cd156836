"""Wave-tank study: summary table and figures from the per-run comparison table.

Input: the CSV of ``python -m analysis.wave_tank`` over all runs of the grid. Output:

* ``summary``: one row per run: first-harmonic height and phase error at the gauge one wavelength
  from the paddle (``REFERENCE_GAUGE``) and the worst of each over the gauges one to two
  wavelengths out, the largest velocity and dynamic-pressure amplitude errors over the probe
  column, pointwise (relative to the theory at that depth) and as a profile (the largest
  deviation over the column relative to the column's largest theoretical amplitude), the height
  decay per wavelength, the same worst height error against linear theory's own transient over
  each window and the largest such window bias (``analysis.paddle_transient``: what an exact
  linear solver would read in the same window; the verdict stays on the steady theory, which
  is the issue's target), the surface-row model's height error at the run's kd and d/dx
  (``analysis.surface_row``: the first-order error of a particle surface whose free-surface
  condition acts on its top row, against which ISPH's measured excess is read), whether the run meets issue #4's targets (``TARGETS``: worst height and
  phase at one to two wavelengths, profile errors), run time and size. The profile measure is
  the one the target is checked on: the pointwise error divides by the amplitude itself, which
  goes to zero for w at the bottom (2.5% of the column's largest at the probe one spacing above
  the bottom at kd = 1, d/dx = 40), where it measures the probe's position more than the flow;
  Each worst height error carries its gauge's standard error (``worst_height_error_stderr_1to2L``,
  the fit's error allowing for a correlated residual, relative to theory), each profile error that
  of the point that sets it (``*_profile_error_stderr``, on the column's scale) and the decay its
  own (``height_decay_stderr_per_wavelength``): a miss smaller than about two of them is not
  resolved by the run's windows. A verdict needs every station it judges:
  ``missing_measurements`` counts the gauges at one to two wavelengths and the profile points
  without a fit, and a target with one of its stations missing is not met;
* ``figure``: three panels: the worst height error over one to two wavelengths against kd for each method (solver and
  discretisation) and resolution; the u, w and dynamic-pressure amplitude profiles against linear theory for the run
  named by ``--profile-kd`` at the finest resolution; error against loop wall time (kd fixed,
  several resolutions): what accuracy a minute of computing buys.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.outputs import save_figure, write_csv  # noqa: E402
from analysis.surface_row import surface_row_prediction  # noqa: E402

REFERENCE_GAUGE = "eta_1.00L"
#: issue #4: first-harmonic height within 3% and phase within 10 deg at the gauges one to two
#: wavelengths from the paddle, u, w and dynamic-pressure amplitude profiles within 5%
TARGETS = dict(height=0.03, phase_deg=10.0, profile=0.05, gauges_wavelengths=(1.0, 2.0))
MARKERS = {"isph": "o", "wcsph": "s"}
COLOURS = {"isph": "tab:blue", "wcsph": "tab:red"}
EXTRA_COLOURS = ("tab:orange", "tab:purple", "tab:green", "tab:brown")


def styles(methods) -> dict:
    """Marker from the solver, colour from the method: the default discretisation of a solver
    keeps its solver colour, other methods take the next free one."""
    out, spare = {}, iter(EXTRA_COLOURS)
    for m in sorted(methods):
        solver = m.split()[0]
        out[m] = dict(marker=MARKERS.get(solver, "x"), color=COLOURS.get(m) or next(spare, "0.5"))
    return out


def gauge_wavelengths(probe: str) -> float:
    """x/L of a generated gauge from its name ("eta_1.50L" -> 1.5); NaN for any other probe."""
    if probe.startswith("eta_") and probe.endswith("L"):
        try:
            return float(probe[4:-1])
        except ValueError:
            pass
    return np.nan


def summary(table: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for run, t in table.groupby("run", sort=True):
        first = t.iloc[0]
        gauge = t[(t.quantity == "elevation") & (t.harmonic == 1) & (t.probe == REFERENCE_GAUGE)]
        decay = t[t.quantity == "height_decay_per_wavelength"]

        def worst_of(values):
            v = values.dropna()
            return float(v.iloc[np.argmax(np.abs(v.values))]) if len(v) else np.nan

        def stderr_at_worst(rows):
            """The relative standard error (correlated residual) of the gauge whose height is worst."""
            v = rows.dropna(subset=["amplitude_error"])
            if not len(v):
                return np.nan
            r = v.iloc[np.argmax(np.abs(v.amplitude_error.values))]
            return float(r.amplitude_stderr_correlated / r.amplitude_theory) if r.amplitude_theory > 0 else np.nan

        def worst(q):
            return worst_of(t[t.quantity == q].amplitude_error)

        first_harmonic = t[(t.quantity == "elevation") & (t.harmonic == 1)]
        lo, hi = TARGETS["gauges_wavelengths"]
        far = first_harmonic[first_harmonic.probe.map(gauge_wavelengths).between(lo - 1e-9, hi + 1e-9)]
        row = dict(
            run=run, solver=first.solver, method=first.method, kd=first.kd, steepness=first.steepness, d_over_dx=first.d_over_dx,
            height_error_1L=float(gauge.amplitude_error.iloc[0]) if len(gauge) else np.nan,
            phase_error_deg_1L=float(gauge.phase_error_deg.iloc[0]) if len(gauge) else np.nan,
            worst_height_error_1to2L=worst_of(far.amplitude_error), worst_phase_error_deg_1to2L=worst_of(far.phase_error_deg),
            worst_height_error_stderr_1to2L=stderr_at_worst(far),
            worst_height_error_vs_transient_1to2L=worst_of(far.amplitude_error_vs_transient),
            worst_linear_window_bias_1to2L=worst_of(far.linear_window_bias),
            worst_u_error=worst("u"), worst_w_error=worst("w"), worst_dynamic_pressure_error=worst("dynamic_pressure"),
            height_decay_per_wavelength=float(decay.amplitude.iloc[0]) if len(decay) else np.nan,
            height_decay_stderr_per_wavelength=float(decay.amplitude_stderr_correlated.iloc[0]) if len(decay) else np.nan,
            surface_row_model_height_error=surface_row_prediction(float(first.kd), float(first.d_over_dx)).height_error,
            wall_time_loop_s=first.wall_time_loop_s, n_particles=first.n_particles, status=first.status,
        )
        for q in ("u", "w", "dynamic_pressure"):
            r = t[t.quantity == q].dropna(subset=["amplitude", "amplitude_theory"])
            scale = r.amplitude_theory.abs().max() if len(r) else np.nan
            row[f"{q}_profile_error"] = row[f"{q}_profile_error_stderr"] = np.nan
            if len(r) and scale > 0:
                deviation = np.abs(r.amplitude - r.amplitude_theory).values
                worst_point = r.iloc[int(np.argmax(deviation))]  # its standard error, on the same scale
                row[f"{q}_profile_error"] = float(deviation.max() / scale)
                row[f"{q}_profile_error_stderr"] = float(worst_point.amplitude_stderr_correlated / scale)
        profiles = [row[f"{q}_profile_error"] for q in ("u", "w", "dynamic_pressure")]
        # the worst values above are over what was measured; a verdict needs every station it
        # judges: a gauge or profile point without a fit (no steady window, a failed probe) is a
        # missing measurement, and a missing measurement meets no target
        profile_points = t[t.quantity.isin(["u", "w", "dynamic_pressure"])]
        row["missing_measurements"] = int(far.amplitude_error.isna().sum() + profile_points.amplitude.isna().sum())
        heights_complete = len(far) > 0 and bool(far.amplitude_error.notna().all())
        phases_complete = len(far) > 0 and bool(far.phase_error_deg.notna().all())
        profiles_complete = len(profile_points) > 0 and bool(profile_points.amplitude.notna().all())
        checks = dict(
            meets_height_target=heights_complete and abs(row["worst_height_error_1to2L"]) <= TARGETS["height"],
            meets_phase_target=phases_complete and abs(row["worst_phase_error_deg_1to2L"]) <= TARGETS["phase_deg"],
            meets_profile_target=profiles_complete and all(abs(e) <= TARGETS["profile"] for e in profiles),
        )
        # a failed run meets no target either
        row.update({k: bool(v) and first.status == "ok" for k, v in checks.items()})
        rows.append(row)
    return pd.DataFrame(rows)


def below(ax) -> None:
    """The legend under its panel: the method labels are too long to sit inside one."""
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1, frameon=False)


def figure(table: pd.DataFrame, out: Path, profile_kd: float, convergence_kd: float) -> None:
    s = summary(table)
    style = styles(s.method.unique())
    fig, axes = plt.subplots(1, 3, figsize=(18, 8))
    ax = axes[0]
    for (method, ddx), g in s.groupby(["method", "d_over_dx"]):
        g = g.sort_values("kd")
        ax.errorbar(g.kd, 100 * g.worst_height_error_1to2L, yerr=100 * g.worst_height_error_stderr_1to2L, capsize=2, **style[method], alpha=0.4 + 0.6 * (ddx / s.d_over_dx.max()), label=f"{method}, d/dx = {ddx:g}")
    for ddx in sorted(s.d_over_dx.unique()):
        kd = np.linspace(s.kd.min(), s.kd.max(), 50)
        ax.plot(kd, [100 * surface_row_prediction(k, ddx).height_error for k in kd], ":", color="0.4", lw=1)
    ax.plot([], [], ":", color="0.4", lw=1, label="surface-row model (analysis.surface_row), each d/dx")
    band = 100 * TARGETS["height"]
    ax.axhspan(-band, band, color="0.9", zorder=0, label=f"issue #4 target ({band:g}%)")
    ax.axhline(0.0, color="k", lw=0.8)
    lo, hi = TARGETS["gauges_wavelengths"]
    ax.set(xlabel="kd", ylabel=f"worst first-harmonic height error, x = {lo:g} to {hi:g} L (%)", title="Wave height where issue #4 judges it (bars: one standard error)")
    below(ax)

    ax = axes[1]
    finest = s[np.isclose(s.kd, profile_kd)].groupby("method").d_over_dx.max()
    for method, ddx in finest.items():
        run = s[(s.method == method) & np.isclose(s.kd, profile_kd) & (s.d_over_dx == ddx)].run.iloc[0]
        t = table[table.run == run]
        for q, ls in (("u", "-"), ("w", "--"), ("dynamic_pressure", ":")):
            r = t[t.quantity == q].sort_values("z")
            scale = r.amplitude_theory.max()
            ax.plot(r.amplitude / scale, r.z, ls=ls, **style[method], label=f"{method} {q}")
            if method == finest.index[0]:
                ax.plot(r.amplitude_theory / scale, r.z, ls=ls, color="k", lw=1.2, label=f"linear theory {q}")
    ax.set(xlabel="amplitude / largest theoretical amplitude in the column", ylabel="z (m)", title=f"Profiles one wavelength out, kd = {profile_kd:g}")
    below(ax)

    ax = axes[2]
    conv = s[np.isclose(s.kd, convergence_kd)]
    for method, g in conv.groupby("method"):
        g = g.sort_values("wall_time_loop_s")
        ax.loglog(g.wall_time_loop_s, np.abs(100 * g.height_error_1L), **style[method], label=method)
        for _, r in g.iterrows():
            ax.annotate(f"d/dx={r.d_over_dx:g}", (r.wall_time_loop_s, abs(100 * r.height_error_1L)), fontsize=7, textcoords="offset points", xytext=(4, 4))
    ax.set(xlabel="time-loop wall time (s)", ylabel="|height error| at x = L (%)", title=f"Error against run time, kd = {convergence_kd:g}")
    below(ax)
    fig.tight_layout()
    save_figure(fig, out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.wave_figures", description="Summary table and figure of the wave-tank study.")
    parser.add_argument("comparison", type=Path, help="CSV of python -m analysis.wave_tank")
    parser.add_argument("--summary", type=Path, required=True)
    parser.add_argument("--figure", type=Path, required=True)
    parser.add_argument("--profile-kd", type=float, default=1.0)
    parser.add_argument("--convergence-kd", type=float, default=1.0)
    args = parser.parse_args(argv)
    table = pd.read_csv(args.comparison)
    s = summary(table)
    write_csv(s, args.summary, float_format="%.5g")
    figure(table, args.figure, args.profile_kd, args.convergence_kd)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
