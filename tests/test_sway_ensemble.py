"""Ensemble statistics of ISPH sway results over isph.amg_seed (analysis.sway_ensemble), on
synthetic comparison rows whose answers are known."""

import numpy as np
import pandas as pd
import pytest

from analysis.sway_ensemble import QUANTITIES, summarise


def members(phases, seeds=None, status=None, omega_prime=0.9, method="isph"):
    n = len(phases)
    rows = pd.DataFrame({
        "run": [f"{method}_w{omega_prime}_s{k}" for k in range(n)], "shape": "semicircle", "method": method,
        "omega_prime": omega_prime, "amplitude_over_draft": 0.1, "draft_over_dx": 5.0,
        "amg_seed": pd.array(seeds if seeds is not None else list(range(n)), dtype="Int64"),
        "status": status or ["ok"] * n, "wall_time_loop_s": 10.0,
        "a22_prime_theory": 0.5, "b22_prime_theory": 0.7,
    })
    for q in QUANTITIES:
        rows[q] = np.linspace(1.0, 2.0, n)
    rows["force_phase_error_deg"] = phases
    return rows


def test_mean_spread_and_range_of_each_quantity():
    e = summarise(members([-10.0, -20.0, -30.0])).iloc[0]
    assert e.n_members == 3 and e.n_failed == 0 and e.seeds == "0 1 2"
    assert e.a22_prime_mean == pytest.approx(1.5) and e.a22_prime_std == pytest.approx(0.5)
    assert (e.a22_prime_min, e.a22_prime_max) == (1.0, 2.0)
    assert e.force_phase_error_deg_mean == pytest.approx(-20.0) and e.force_phase_error_deg_std == pytest.approx(10.0)


def test_phases_are_averaged_on_the_circle():
    """+170 and -170 deg average to 180, not 0; their spread is 14.1 deg (10 deg either side)."""
    e = summarise(members([170.0, -170.0])).iloc[0]
    assert abs(abs(e.force_phase_error_deg_mean) - 180.0) < 1e-9
    assert e.force_phase_error_deg_std == pytest.approx(np.sqrt(200.0))
    assert e.force_phase_error_deg_max - e.force_phase_error_deg_min == pytest.approx(20.0)


def test_failed_members_are_counted_not_averaged():
    rows = members([-10.0, -99.0, -30.0], seeds=[5, 6, 7], status=["ok", "failed: time step collapsed", "ok"])
    rows.loc[1, QUANTITIES] = np.nan
    e = summarise(rows).iloc[0]
    assert (e.n_members, e.n_failed, e.failed_seeds) == (3, 1, "6")
    assert e.force_phase_error_deg_mean == pytest.approx(-20.0)


def test_a_completed_member_without_a_value_is_counted_out_of_it():
    """A member that completed but has no fitted value (e.g. no window for its radiated wave) is
    left out of that quantity's statistics, and the count says so: the mean of one member must
    not read as an ensemble's."""
    rows = members([-10.0, -20.0, -30.0])
    rows.loc[[1, 2], "radiated_amplitude_ratio"] = np.nan
    e = summarise(rows).iloc[0]
    assert e.n_failed == 0 and e.radiated_amplitude_ratio_n == 1 and e.a22_prime_n == 3
    assert e.radiated_amplitude_ratio_mean == pytest.approx(1.0)


def test_grid_points_are_separate_ensembles():
    table = summarise(pd.concat([members([-10.0, -12.0], omega_prime=0.6), members([-1.0, -3.0], omega_prime=1.0)], ignore_index=True))
    assert list(table.omega_prime) == [0.6, 1.0] and list(table.force_phase_error_deg_mean.round(9)) == [-11.0, -2.0]


def test_a_repeated_seed_or_a_seedless_run_is_refused():
    with pytest.raises(ValueError, match="share an isph.amg_seed"):
        summarise(members([-10.0, -12.0], seeds=[3, 3]))
    rows = members([-10.0, -12.0])
    rows["amg_seed"] = pd.array([1, None], dtype="Int64")
    with pytest.raises(ValueError, match="must be ISPH runs"):
        summarise(rows)
