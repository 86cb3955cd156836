"""standing_wave, WCSPH: period of the first sloshing mode against linear theory.

Measured with the default scene (L = 1 m, d = 0.5 m, kd = pi/2, d/dx = 25, a = 0.01 m, h = 1.3 dx,
quartic, DBC walls), 3 s, signal = gauge(L/4) - gauge(3L/4), first with the plain pressure gradient:

* symmetric pressure gradient, sum m_j (p_i + p_j)/(rho_i rho_j) grad W: T = 0.903 s against the
  linear 1.182 s, -23.7%, amplitude decaying 25% per period. The error does not depend on dx
  (-24.1% at d/dx = 50), on c0 (-24.1% at 20 sqrt(gd)), on the wall model (-23.0% with
  Adami-extrapolated walls), nor on viscosity and density diffusion; it does depend on h/dx
  (-8.1% at h = 1.6 dx) and on a/dx (-7.4% at a = 0.05 m). Sub-particle motion of a square lattice
  under a positive (hydrostatic) pressure makes the particles an elastic crystal whose shear
  stiffness adds to gravity's restoring force (test_lattice_elasticity). Fickian shifting leaves
  it unchanged; the difference form L_i (p_j - p_i) was unstable.
* hydrostatic split (the default of every scene with a still-water level; plain gradient): the symmetric form
  applied to p - rho0 g q(z), q a still-water hydrostatic head that is zero above the clearance
  z = -a (the trough depth, so no surface particle carries it) and fades in over 2h below,
  with rho0 g grad q added exactly. It removes most of the background pressure that stiffens the
  lattice: T error -7.5%, decay 24% per period. A reference reaching up to the surface (no
  clearance, no fade) was unstable: the surface particles' truncated kernel sums turn
  p - rho0 g q into a force of order g q / h that deepens troughs. Without the clearance (fade
  from z = 0) the same happens as soon as troughs reach below the fade: at a = 0.05 m, d/dx = 50
  the period came out +12.8% with kinks in the signal.

Convergence (hydrostatic split, 3 s, error of T against linear theory):

=====================  ==========  ==========  ==========  ==========
kernel, h              a = 0.01 m  a = 0.025   a = 0.05    a = 0.05
                       d/dx = 25   d/dx = 25   d/dx = 25   d/dx = 50
=====================  ==========  ==========  ==========  ==========
quartic, 1.3 dx        -7.5%       -7.5%       -5.2%       -2.9%
Wendland C2, 1.7 dx    -4.4%       -3.1%       -2.9%       -1.4%
=====================  ==========  ==========  ==========  ==========

The error shrinks with a/dx and with the kernel
support: the lattice is elastic for sub-particle motion, and a wider support makes it softer.
Issue #2's 2% is met at a/dx = 5 with the support DualSPHysics uses (h = 1.2 sqrt(2) dx ~ 1.7
dx, Wendland C2): -1.4%. At a = 0.05 m (ka = 0.157) the finite-amplitude period is longer than
the linear one by 0.24% (Tadjbakhsh & Keller 1960, kd = pi/2), a small share of that error.
With the quartic at h = 1.3 dx and the plain gradient the 2% is missed.

Kernel gradient correction of the pressure term (``wcsph.gradient_correction: true``, the default
since 2026-12-23; (L_i + L_j)/2 grad W_ij wherever det M >= 0.6, so not on the free-surface rows) removes
the rest of the lattice stiffness (test_lattice_elasticity). Same default scene (quartic, 1.3 dx,
DBC walls, a = 0.01 m): T error -1.55%, decay 18.7% per period at d/dx = 25; -0.64%, 8.8% at
d/dx = 50 (uncorrected: -7.46%, 24.2% at d/dx = 25). Corrected on every row (det M >= 0.1):
-1.25%. Wendland C2 at 1.7 dx, d/dx = 25: -4.55% corrected against -4.38% plain with DBC walls,
-0.67% against -1.35% with extrapolated walls, so at that support the remaining error is the DBC
wall's, not the lattice's.
"""

import math

import numpy as np
import pytest

from analysis.oscillation import fit_damped_oscillation


def linear_period(length, depth, mode=1, g=9.81):
    k = mode * math.pi / length
    return 2 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


@pytest.fixture(scope="module")
def symmetric_sloshing(tmp_path_factory):
    return _sloshing(tmp_path_factory, ["--set", "wcsph.pressure_gradient=symmetric", "--set", "wcsph.gradient_correction=false"])


@pytest.fixture(scope="module")
def sloshing(tmp_path_factory):
    """The scene's defaults: hydrostatic split and the pressure term's gradient correction."""
    return _sloshing(tmp_path_factory, [])


@pytest.fixture(scope="module")
def plain_sloshing(tmp_path_factory):
    """The hydrostatic split alone (the scene default before 2026-12-23)."""
    return _sloshing(tmp_path_factory, ["--set", "wcsph.gradient_correction=false"])


def _sloshing(tmp_path_factory, extra):
    import xarray as xr

    from solver.cli import main

    out = tmp_path_factory.mktemp("slosh") / "slosh.nc"
    assert main(["run", "standing_wave", "-o", str(out), "--no-progress", "--set", "time.end=3.0"] + extra) == 0
    ds = xr.load_dataset(out)
    # gauges at L/4 and 3L/4 move in antiphase in mode 1; the difference cancels even harmonics
    signal = ds.elevation.sel(gauge=0).values - ds.elevation.sel(gauge=1).values
    return ds, signal, fit_damped_oscillation(ds.time.values, signal)


def test_sloshing_starts_as_linear_theory_and_stays_mode_one(sloshing):
    ds, signal, fit = sloshing
    assert ds.attrs["status"] == "ok"
    t = ds.time.values
    omega = 2 * math.pi / linear_period(1.0, 0.5)
    # velocity start: eta = -a cos(kx) sin(omega t); over the first tenth of a period the surface
    # follows linear theory within 15% (gauge resolution dx/4 = 5 mm is 70% of a; interpolation
    # makes it sub-millimetre, see test_probes). Measured 1.47% with the default gradient correction
    # (0.94% plain, 2026-12-23), so 3% too: a start that is not linear theory's fails that
    early = (t > 0.02) & (t < 0.12)
    theory = -2 * 0.01 * math.cos(math.pi / 4) * np.sin(omega * t[early])
    assert np.max(np.abs(signal[early] - theory)) < 0.15 * np.max(np.abs(theory))
    assert np.max(np.abs(signal[early] - theory)) < 0.03 * np.max(np.abs(theory))
    # the two gauges stay in antiphase (mode 1): correlation close to -1 (measured -0.967, -0.980 plain; what
    # moves both gauges together, mode 4 or a drift of the mean level, raises it)
    g0, g1 = ds.elevation.sel(gauge=0).values, ds.elevation.sel(gauge=1).values
    assert np.corrcoef(g0, g1)[0, 1] < -0.95
    # one damped mode describes the record: residual 2.8% of the amplitude measured (2.5% plain), 8% allowed
    assert fit.residual_rms < 0.08 * abs(fit.amplitude)


def test_period_error_is_the_measured_lattice_stiffness(symmetric_sloshing):
    _, _, fit = symmetric_sloshing
    error = fit.period / linear_period(1.0, 0.5) - 1.0
    print(f"standing wave WCSPH, symmetric: T = {fit.period:.4f} s, error {100 * error:+.1f}%, decay/period {100 * fit.decay_per_period:.1f}%")
    assert -0.27 < error < -0.20  # measured -23.7% (module docstring): a regression guard, not a target


def test_hydrostatic_split_removes_most_of_the_stiffness(plain_sloshing):
    _, _, fit = plain_sloshing
    error = fit.period / linear_period(1.0, 0.5) - 1.0
    print(f"standing wave WCSPH, split: T = {fit.period:.4f} s, error {100 * error:+.1f}%, decay/period {100 * fit.decay_per_period:.1f}%")
    assert -0.10 < error < -0.05  # measured -7.5% (module docstring): a regression guard, not a target
    assert fit.decay_per_period < 0.28  # measured 24%


def test_period_within_two_percent_of_linear_theory(sloshing, plain_sloshing):
    """Issue #2's 2%, with the scene's defaults (quartic at h = 1.3 dx, DBC walls, the pressure
    term's gradient correction, its matrices kept to 0.01 h): measured -1.60%, decay 18.9% per
    period, over these 3 s (-1.55%, 18.7% with L rebuilt at every evaluation). The error grows as
    the wave decays: over the scene's full 4 s the same run gives -2.06% (-2.09% rebuilt every
    evaluation; README, "Foundation scenes"). The correction must also be what meets it: the
    same run without it is at least three times as far off (measured -7.46%, 24.2% per period)."""
    _, _, fit = sloshing
    error = fit.period / linear_period(1.0, 0.5) - 1.0
    plain_error = plain_sloshing[2].period / linear_period(1.0, 0.5) - 1.0
    print(f"standing wave WCSPH, defaults: T = {fit.period:.4f} s, error {100 * error:+.2f}%, decay/period {100 * fit.decay_per_period:.1f}%; plain gradient {100 * plain_error:+.2f}%")
    assert abs(error) < 0.02
    assert abs(plain_error) > 3.0 * abs(error)
    assert fit.decay_per_period < 0.22  # measured 18.9% (uncorrected 24.2%)


@pytest.fixture(scope="module")
def every_evaluation_sloshing(tmp_path_factory):
    """The default correction with its matrices rebuilt at every evaluation."""
    return _sloshing(tmp_path_factory, ["--set", "wcsph.correction_refresh=0"])


def test_keeping_the_matrices_leaves_the_period_and_decay(sloshing, every_evaluation_sloshing):
    """The default keeps L until a particle has moved 0.01 h (``wcsph.correction_refresh``). Over
    these 3 s that moved the period error from -1.55% to -1.60% and the decay per period from
    18.7% to 18.9% (0.02 h: -1.66%, 19.0%; 0.1 h: -1.65%, 21.7%, README). Bounds: a fifth of
    issue #2's 2% for the period and one point of decay, eight and five times what was measured;
    keeping L ten times as long (0.1 h) moved the decay by 3.0 points and fails."""
    t_lin = linear_period(1.0, 0.5)
    kept, every = sloshing[2], every_evaluation_sloshing[2]
    print(f"standing wave WCSPH: L kept {100 * (kept.period / t_lin - 1):+.2f}%, {100 * kept.decay_per_period:.1f}%; every evaluation {100 * (every.period / t_lin - 1):+.2f}%, {100 * every.decay_per_period:.1f}%")
    assert abs(kept.period - every.period) / t_lin < 0.004
    assert abs(kept.decay_per_period - every.decay_per_period) < 0.01
    assert sloshing[0].attrs["correction_matrix_builds"] < 0.1 * every_evaluation_sloshing[0].attrs["correction_matrix_builds"]  # measured 2.5%


RESOLVED = ["--set", "kernel=wendland_c2", "--set", "resolution.h_over_dx=1.7", "--set", "wave.amplitude=0.05", "--set", "wcsph.gradient_correction=false"]


@pytest.fixture(scope="module")
def resolved_sloshing(tmp_path_factory):
    """Wendland C2 at h = 1.7 dx, a = 0.05 m, plain gradient, at d/dx = 25 and 50: (coarse fit, fine fit)."""
    coarse = _sloshing(tmp_path_factory, RESOLVED + ["--set", "resolution.dx=0.02"])[2]
    fine = _sloshing(tmp_path_factory, RESOLVED + ["--set", "resolution.dx=0.01"])[2]
    return coarse, fine


@pytest.mark.slow  # 233 s of the default suite's 1329 s (CI, 2026-12-23); the next test keeps the 2% in it
def test_resolved_sloshing_period_converges_to_within_two_percent(resolved_sloshing):
    """Issue #2's 2%, where the wave is resolved (a = 5 dx at d/dx = 50) by a kernel support wide
    enough that the lattice's shear elasticity is small; the error must also fall with dx."""
    coarse, fine = resolved_sloshing
    t_lin = linear_period(1.0, 0.5)
    e_coarse, e_fine = coarse.period / t_lin - 1.0, fine.period / t_lin - 1.0
    print(f"standing wave WCSPH, Wendland C2 h = 1.7 dx, a = 0.05 m: error {100 * e_coarse:+.2f}% (d/dx = 25), {100 * e_fine:+.2f}% (d/dx = 50); decay/period {100 * coarse.decay_per_period:.1f}%, {100 * fine.decay_per_period:.1f}%")
    assert abs(e_fine) < 0.02  # measured -1.4%
    assert abs(e_fine) < abs(e_coarse)  # measured -2.9% at d/dx = 25
    assert fine.decay_per_period < 0.10  # measured 5.2%


def study_method_options(name: str, config: str = "quick.yaml") -> list[str]:
    """``--set`` options of a wave-study method, as the study's scene generator maps them onto scene
    keys, without its spacing (the scene's own d/dx is kept). ``config="full.yaml"`` takes the
    method as ``--configfile workflow/config/full.yaml`` makes it: full.yaml on top of quick.yaml."""
    from test_workflow import scene_generator

    wave_scene, settings = scene_generator(config=config)
    method = settings["methods"][name]
    keys = wave_scene.method_keys(method, dx=0.0)
    del keys["resolution"]["dx"]
    options = []
    for section, value in keys.items():
        items = value.items() if isinstance(value, dict) else [(None, value)]
        for field, v in items:
            options += ["--set", f"{section}.{field}={str(v).lower() if isinstance(v, bool) else v}" if field else f"{section}={v}"]
    return options


def test_the_studys_corrected_wcsph_meets_two_percent_at_d_over_dx_25(tmp_path_factory):
    """Issue #2's 2% with the method the wave study runs as its best WCSPH (Wendland C2 at 1.7 dx,
    laminar viscosity, extrapolated walls, the pressure term's kernel gradient correction blended
    in over det M = 0.5-0.8), at the default scene's d/dx = 25 and a = 0.05 m (a/dx = 2.5).
    Measured (2026-12-23, 3 s, one thread): +0.44%, decay 0.1% per period (+0.42% with
    split_depth 4); at a = 0.01 m -1.88% (-0.20% with split_depth 4), too close to 2% for a test.
    The plain Wendland at the same a and d/dx: -2.86%, 7.5% per period."""
    _, _, fit = _sloshing(tmp_path_factory, study_method_options("wcsph_corrected") + ["--set", "wave.amplitude=0.05"])
    error = fit.period / linear_period(1.0, 0.5) - 1.0
    print(f"standing wave WCSPH, the study's corrected method, a = 0.05 m: T = {fit.period:.4f} s, error {100 * error:+.2f}%, decay/period {100 * fit.decay_per_period:.1f}%")
    assert abs(error) < 0.02  # issue #2's target; measured +0.44%
    assert fit.decay_per_period < 0.03  # measured 0.1% (plain Wendland 7.5%)


def test_the_full_studys_split_over_4h_keeps_the_small_standing_wave_within_one_percent(tmp_path_factory):
    """The full study's corrected WCSPH fades the hydrostatic split's reference in over 4h
    (full.yaml), because at d/dx = 40 the 2h fade ended at the wave tank's top velocity point. The
    standing wave is where 4h could cost: below the fade the pair term carries a background pressure
    rho0 g (a + split_depth h / 2), whose lattice stiffness shortens the period (-7.46% to -10.38%
    for the plain quartic). For this method at a = 0.01 m the measured period error (2026-12-23,
    3 s, one thread) is -0.20% with 4h against -1.88% with 2h, decay 1.4% and 2.3% per period: the
    bound of 1% fails if 4h made it as stiff as 2h, and issue #2's 2% with it."""
    options = study_method_options("wcsph_corrected", "full.yaml")
    assert "wcsph.split_depth=4.0" in options  # the setting this test is about
    _, _, fit = _sloshing(tmp_path_factory, options)
    error = fit.period / linear_period(1.0, 0.5) - 1.0
    print(f"standing wave WCSPH, the full study's corrected method (split over 4h), a = 0.01 m: T = {fit.period:.4f} s, error {100 * error:+.2f}%, decay/period {100 * fit.decay_per_period:.1f}%")
    assert abs(error) < 0.01  # measured -0.20% (2h: -1.88%)
    assert fit.decay_per_period < 0.03  # measured 1.4%
