"""analysis.sway_figures on a hand-made grid: runs at two resolutions and two amplitudes are told
apart in the legend, and the ensemble bars of different grid points at one frequency do not
coincide."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from analysis import sway_figures  # noqa: E402


def grid():
    rows = []
    for res in (10, 20):
        for amp in (0.1, 0.2):
            for w in (0.5, 1.0):
                rows.append(dict(method="isph", amplitude_over_draft=amp, draft_over_dx=res, omega_prime=w, a22_prime=0.5, b22_prime=0.6, radiated_amplitude_ratio=0.9))
    return pd.DataFrame(rows)


def test_runs_at_two_resolutions_get_their_own_legend_entries(monkeypatch, tmp_path):
    saved = {}
    monkeypatch.setattr(sway_figures, "save_figure", lambda fig, out: saved.setdefault("fig", fig))
    sway_figures.figure(grid(), "rectangle", 0.2, 0.1, 0.5, tmp_path / "sway.png")
    labels = saved["fig"].axes[0].get_legend_handles_labels()[1]
    runs = [label for label in labels if label.startswith("isph")]
    assert sorted(runs) == ["isph, a/T = 0.1, T/dx = 10", "isph, a/T = 0.1, T/dx = 20", "isph, a/T = 0.2, T/dx = 10", "isph, a/T = 0.2, T/dx = 20"]
    plt.close(saved["fig"])


def test_ensemble_bars_of_one_frequency_are_set_apart():
    ensemble = grid().assign(n_members=3, n_failed=0, a22_prime_min=0.4, a22_prime_max=0.6)
    fig, ax = plt.subplots()
    sway_figures.ensemble_bars(ax, ensemble, "a22_prime", {"isph": {"color": "C0", "marker": "o"}})
    bars = ax.collections
    assert len(bars) == 4
    xs = {round(float(seg[0][0]), 9) for bar in bars for seg in bar.get_segments()}
    assert len(xs) == 8  # four sets at each of the two frequencies, none on top of another
    plt.close(fig)
