"""The spread of ISPH's sway results over an ensemble of round-off perturbations.

An ISPH run is bit-reproducible for one ``isph.amg_seed`` (on a given thread count); another seed
changes the pressure solves at 1e-12, and the particle flow can amplify that to a force 10-30 deg
off (README, "How far one ISPH body force can be trusted"). A single run is then one sample; the
members of one grid point (same method, shape, omega', a/T and T/dx, different seeds) give its
mean, spread and failure count. A member whose run failed its health check is counted, and left
out of the statistics.

Phases are averaged on the circle (the mean is the angle of the mean phasor); their spread is that
of the deviations from it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from .outputs import write_csv
from .sway_comparison import compare_sway

#: what makes two runs members of one ensemble (everything but the seed)
GRID_KEYS = ["shape", "method", "omega_prime", "amplitude_over_draft", "draft_over_dx"]
#: the measured values whose spread is reported; the phase is the one angle among them
QUANTITIES = ["a22_prime", "b22_prime", "force_amplitude_error", "force_phase_error_deg", "radiated_amplitude_ratio", "radiated_error"]
ANGLES = {"force_phase_error_deg"}
#: digits the grid keys are rounded to before grouping (they are recomputed from each run's file)
KEY_DIGITS = 9


def _spread(values: np.ndarray, angle: bool) -> dict:
    if values.size == 0:
        return dict(mean=np.nan, std=np.nan, min=np.nan, max=np.nan)
    if angle:
        centre = float(np.degrees(np.angle(np.mean(np.exp(1j * np.radians(values))))))
        deviation = (values - centre + 180.0) % 360.0 - 180.0
        return dict(mean=centre, std=float(np.std(deviation, ddof=1)) if values.size > 1 else np.nan, min=centre + deviation.min(), max=centre + deviation.max())
    return dict(mean=float(values.mean()), std=float(values.std(ddof=1)) if values.size > 1 else np.nan, min=float(values.min()), max=float(values.max()))


def summarise(members: pd.DataFrame) -> pd.DataFrame:
    """One row per grid point of the comparison rows ``members`` (``compare_sway`` rows, ISPH
    runs with their ``amg_seed``): member and failure counts, the seeds, and mean, sample standard
    deviation, minimum and maximum of each of ``QUANTITIES`` over the members that completed and
    have that value (``<quantity>_n`` of them)."""
    missing = [c for c in GRID_KEYS + QUANTITIES + ["amg_seed", "status", "run", "a22_prime_theory", "b22_prime_theory", "wall_time_loop_s"] if c not in members]
    if missing:
        raise ValueError(f"ensemble members need the sway comparison's columns; missing: {', '.join(missing)}")
    if members.amg_seed.isna().any():
        runs = ", ".join(members.run[members.amg_seed.isna()])
        raise ValueError(f"ensemble members must be ISPH runs with an isph.amg_seed; {runs} has none")
    keyed = members.assign(**{k: members[k].round(KEY_DIGITS) for k in GRID_KEYS if k not in ("shape", "method")})
    rows = []
    for key, group in keyed.groupby(GRID_KEYS, sort=True):
        seeds = group.amg_seed.astype(int)
        if seeds.duplicated().any():
            raise ValueError(f"runs {', '.join(group.run[seeds.duplicated(keep=False)])} share an isph.amg_seed: they are the same member; give each member its own seed")
        ok = group[group.status == "ok"]
        row = dict(zip(GRID_KEYS, key))
        row.update(
            n_members=len(group), n_failed=int((group.status != "ok").sum()),
            seeds=" ".join(str(s) for s in sorted(seeds)), failed_seeds=" ".join(str(s) for s in sorted(seeds[group.status != "ok"])),
            # the theory is the grid point's, in every member's row (failed ones included)
            a22_prime_theory=float(group.a22_prime_theory.iloc[0]), b22_prime_theory=float(group.b22_prime_theory.iloc[0]),
        )
        for quantity in QUANTITIES:
            values = ok[quantity].to_numpy(dtype=float)
            finite = values[np.isfinite(values)]
            # a completed member without this value (no window for its fit) is left out of the
            # statistics, and the count says over how many members they are
            row[f"{quantity}_n"] = int(finite.size)
            for stat, value in _spread(finite, quantity in ANGLES).items():
                row[f"{quantity}_{stat}"] = value
        row["wall_time_loop_s_mean"] = float(ok.wall_time_loop_s.mean()) if len(ok) else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.sway_ensemble", description="Mean, spread and failures of ISPH sway results over ensembles of isph.amg_seed: one row per grid point.")
    parser.add_argument("runs", nargs="+", type=Path, help="sway_section netCDF outputs of ISPH runs: every member of every grid point")
    parser.add_argument("-o", "--output", type=Path, required=True, help="CSV of the ensemble statistics to write")
    parser.add_argument("--members", type=Path, help="also write the members' comparison rows (CSV)")
    args = parser.parse_args(argv)
    members = pd.concat([compare_sway(p) for p in args.runs], ignore_index=True)
    try:
        summary = summarise(members)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}")
    if args.members:
        write_csv(members, args.members)
    write_csv(summary, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
