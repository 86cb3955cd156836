"""Wave tank: paddle motion, damping layer, scene layout, and waves against linear wavemaker theory."""

import math

import numpy as np
import pytest

from analysis import wavemaker as wm
from solver.damping import damp_velocities
from solver.motion import RampedSine, apply_motions, set_accelerations, set_velocities
from solver.particles import BOUNDARY, FIXED_WALL_GROUP, FLUID
from solver.scenes import build_scene, load_config
from solver.scenes.wave_tank import PADDLE_GROUP


# --- paddle motion -----------------------------------------------------------------------------


def test_ramped_sine_velocity_and_acceleration_are_the_derivatives():
    """Central differences of position and velocity match the analytic velocity and acceleration
    through the ramp, across its end and after it. Central differences at step 1e-5 s are exact to
    ~1e-10 where the path is smooth; straddling the ramp's end, where the third derivative jumps,
    they are off by ~eps x jump ~ 2e-7 m/s^2, hence 1e-6. A ramp with a jump in r'' (a
    half-cosine ramp of 2.7 s, not a whole number of half periods) would be off by ~0.1 there."""
    path = RampedSine(amplitude=0.04, omega=4.0, ramp=2.7)
    eps = 1e-5
    for t in np.concatenate((np.linspace(0.05, 6.0, 37), [2.7 - 2e-5, 2.7, 2.7 + 2e-5])):
        x_p, x_m = path.displacement(t + eps)[0], path.displacement(t - eps)[0]
        v_p, v_m = path.velocity(t + eps)[0], path.velocity(t - eps)[0]
        assert path.velocity(t)[0] == pytest.approx((x_p - x_m) / (2 * eps), abs=1e-9)
        assert path.acceleration(t)[0] == pytest.approx((v_p - v_m) / (2 * eps), abs=1e-6)


def test_ramped_sine_starts_at_rest_and_reaches_the_full_stroke():
    path = RampedSine(amplitude=0.04, omega=4.0, ramp=3.0)
    assert path.displacement(0.0) == (0.0, 0.0)
    assert path.velocity(0.0) == (0.0, 0.0)
    assert path.acceleration(0.0) == (0.0, 0.0)
    t = np.linspace(3.0, 3.0 + 2 * math.pi / 4.0, 2001)
    x = np.array([path.displacement(s)[0] for s in t])
    assert x.max() == pytest.approx(0.04, rel=1e-6)
    # after the ramp the paddle follows the clock of analysis.wavemaker exactly
    np.testing.assert_allclose(x, wm.paddle_position(t, 4.0, 0.08), atol=1e-15)


def test_ramped_sine_ramps_down_smoothly_to_rest_at_its_stop():
    """The ramp down mirrors the ramp up: derivatives stay consistent (central differences, as
    above) through both ends of it, and the paddle is at rest at its mean position afterwards."""
    omega, ramp, stop = 4.0, 1.5, 4.0
    path = RampedSine(amplitude=0.04, omega=omega, ramp=ramp, stop=stop)
    free = RampedSine(amplitude=0.04, omega=omega, ramp=ramp)
    eps = 1e-5
    for t in np.concatenate((np.linspace(3.0, 6.5, 29), [stop - 2e-5, stop, stop + ramp - 2e-5, stop + ramp])):
        x_p, x_m = path.displacement(t + eps)[0], path.displacement(t - eps)[0]
        v_p, v_m = path.velocity(t + eps)[0], path.velocity(t - eps)[0]
        assert path.velocity(t)[0] == pytest.approx((x_p - x_m) / (2 * eps), abs=1e-9)
        assert path.acceleration(t)[0] == pytest.approx((v_p - v_m) / (2 * eps), abs=1e-6)
    for t in (0.5, 2.0, stop):
        assert path.displacement(t) == free.displacement(t)
    for t in (stop + ramp, stop + ramp + 0.3, 20.0):
        assert path.displacement(t) == (0.0, 0.0) and path.velocity(t) == (0.0, 0.0) and path.acceleration(t) == (0.0, 0.0)
    for bad in (dict(ramp=0.0, stop=3.0), dict(ramp=2.0, stop=1.0)):
        with pytest.raises(ValueError, match="stop"):
            RampedSine(amplitude=0.04, omega=omega, **bad)


def test_motion_moves_only_its_group():
    cfg = load_config("wave_tank", ["resolution.dx=0.05"])
    scene = build_scene(cfg)
    p = scene.particles
    before = (p.x.copy(), p.z.copy())
    apply_motions(p, scene.motions, 4.0)
    moved = p.group == PADDLE_GROUP
    shift = scene.motions[0].path.displacement(4.0)[0]
    np.testing.assert_allclose(p.x[moved], p.x_rest[moved] + shift)
    np.testing.assert_array_equal(p.x[~moved], before[0][~moved])
    np.testing.assert_array_equal(p.z, before[1])
    ax, az = np.zeros(p.n), np.zeros(p.n)
    set_accelerations(ax, az, p.group, scene.motions, 4.0)
    assert np.all(ax[moved] == scene.motions[0].path.acceleration(4.0)[0]) and np.all(ax[~moved] == 0.0)
    # the integrators keep these arrays from one evaluation to the next while every neighbour-list
    # build re-sorts the particles: a slot the paddle held may then hold a fixed wall's dummy
    p.permute(np.random.default_rng(3).permutation(p.n))
    moved = p.group == PADDLE_GROUP
    set_accelerations(ax, az, p.group, scene.motions, 4.5)
    assert np.all(ax[moved] == scene.motions[0].path.acceleration(4.5)[0]) and np.all(ax[~moved] == 0.0) and np.all(az == 0.0)
    set_velocities(p, scene.motions, 5.0)
    assert np.all(p.u[moved] == scene.motions[0].path.velocity(5.0)[0])


# --- damping layer -----------------------------------------------------------------------------


def test_damping_factor_ramps_quadratically_from_zero():
    x = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    u, w = np.ones(5), -np.ones(5)
    kind = np.array([FLUID, FLUID, FLUID, FLUID, BOUNDARY], dtype=np.int8)
    mass = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    taken = damp_velocities(x, u, w, mass, kind, 1.0, 1.0, 2.0, 0.1, 1.0)
    expected = np.exp(-2.0 * np.array([0.0, 0.0, 0.25, 1.0]) * 0.1)
    np.testing.assert_allclose(u[:4], expected, rtol=1e-14)
    np.testing.assert_allclose(w[:4], -expected, rtol=1e-14)
    assert u[4] == 1.0  # boundary particles keep the velocity their motion gives them
    # the kinetic energy it returns is the fluid's change: 0.5 m (f^2 - 1) |u|^2, |u|^2 = 2 at the start
    assert taken == pytest.approx(np.sum(0.5 * mass[:4] * (expected**2 - 1.0) * 2.0), rel=1e-13)


def test_near_end_layer_mirrors_the_far_end_one():
    x = np.array([-0.5, -1.0, -1.5, -2.0])
    u, w = np.ones(4), np.ones(4)
    damp_velocities(x, u, w, np.ones(4), np.zeros(4, dtype=np.int8), -1.0, 1.0, 2.0, 0.1, -1.0)
    np.testing.assert_allclose(u, np.exp(-2.0 * np.array([0.0, 0.0, 0.25, 1.0]) * 0.1), rtol=1e-14)


def test_damping_factor_stays_in_zero_one_for_any_step():
    x, u, w = np.array([5.0]), np.array([1.0]), np.array([1.0])
    damp_velocities(x, u, w, np.ones(1), np.zeros(1, dtype=np.int8), 0.0, 1.0, 1e3, 10.0, 1.0)
    assert 0.0 <= u[0] <= 1.0


# --- scene layout ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def default_tank():
    return build_scene(load_config("wave_tank"))


def test_stroke_from_the_biesel_transfer_function(default_tank):
    """The paddle amplitude is S/2 with S = H / (H/S)(kd) of analysis.wavemaker, for the target
    kd = 1 and H/L = 0.02 of the default scene."""
    motion = default_tank.motions[0].path
    omega = math.sqrt(9.81 * 2.0 * math.tanh(1.0))
    height = 0.02 * math.pi
    assert motion.omega == pytest.approx(omega, rel=1e-14)
    assert 2 * motion.amplitude == pytest.approx(float(wm.stroke_for_wave(height, omega, 0.5)), rel=1e-12)
    assert default_tank.attributes["paddle_stroke"][0] == pytest.approx(2 * motion.amplitude)


def test_period_and_height_give_the_same_tank_as_kd_and_steepness():
    omega = math.sqrt(9.81 * 2.0 * math.tanh(1.0))
    a = build_scene(load_config("wave_tank", ["resolution.dx=0.05"]))
    b = build_scene(load_config("wave_tank", ["resolution.dx=0.05", "wave.kd=null", f"wave.period={2 * math.pi / omega!r}", "wave.steepness=null", f"wave.height={0.02 * math.pi!r}"]))
    for key in ("wave_omega", "wave_number", "paddle_stroke", "tank_length"):
        assert a.attributes[key][0] == pytest.approx(b.attributes[key][0], rel=1e-10), key


def test_paddle_walls_and_layer_layout(default_tank):
    sc, p = default_tank, default_tank.particles
    dx = sc.dx
    paddle = p.group == PADDLE_GROUP
    assert np.allclose(np.unique(np.round(p.x[paddle] / dx, 6)), [-2.5, -1.5, -0.5])  # three layers behind the face x = 0
    fluid = p.kind == FLUID
    assert p.x[fluid].min() == pytest.approx(0.5 * dx) and p.z[fluid].max() == pytest.approx(-0.5 * dx)
    walls = p.group == FIXED_WALL_GROUP
    # the bottom reaches behind the paddle's farthest backward position
    assert p.x[walls].min() < -sc.motions[0].path.amplitude - 3 * dx
    wavelength = 2 * math.pi / sc.attributes["wave_number"][0]
    assert sc.damping.length == pytest.approx(wavelength)
    assert sc.damping.x_start + sc.damping.length == pytest.approx(sc.attributes["tank_length"][0])
    assert sc.damping.max_rate == pytest.approx(3.0 * sc.motions[0].path.omega)
    # generated stations: gauges at 0.5, 1, 1.5, 2 wavelengths; a probe column at one wavelength
    np.testing.assert_allclose(sc.probes.gauge_x, np.array([0.5, 1.0, 1.5, 2.0]) * wavelength)
    assert sc.probes.gauge_names[1] == "eta_1.00L"
    assert len(sc.probes.velocity_names) == 8 and np.allclose(sc.probes.velocity_x, wavelength)
    top = sc.probes.velocity_z.max()
    assert top <= -(0.5 * sc.attributes["wave_height_target"][0] + 2 * sc.h) + 1e-12  # support below the trough


def test_default_tank_gives_its_farthest_gauge_three_periods_before_the_layer_reflects(default_tank):
    """The default tank's damping layer starts far enough beyond the farthest station that a
    reflection from it (the layer is not a perfect absorber) returns there only after
    REFLECTION_FREE_PERIODS whole steady periods."""
    from analysis.harmonics import steady_window
    from analysis.wave_tank import REFLECTION_MARGIN_PERIODS
    from solver.scenes.wave_tank import REFLECTION_FREE_PERIODS

    sc = default_tank
    x_far = max(sc.probes.gauge_x)
    window = steady_window(x_far, sc.motions[0].path.omega, 0.5, sc.attributes["paddle_ramp_duration"][0], reflection_distance=sc.damping.x_start - x_far, t_end=1e3, reflection_margin_periods=REFLECTION_MARGIN_PERIODS)
    assert window.n_periods == REFLECTION_FREE_PERIODS, window


def test_a_scene_without_a_paddle_builds_none():
    """Scenes name what they need: the closed tanks have no motion and no damping layer."""
    for name in ("still_water", "standing_wave", "dam_break"):
        sc = build_scene(load_config(name))
        assert sc.motions == [] and sc.damping is None, name


# --- waves against linear theory (coarse tank) -----------------------------------------------

COARSE = [
    "resolution.dx=0.05",  # d/dx = 10, H/dx = 1.3: the coarsest tank that resolves the wave
    "stations.gauges_wavelengths=[0.5]",
    "stations.profile_wavelengths=0.5",
    "stations.profile_points=3",
    "time.end=9.5",  # the steady window at x = L/2 runs from 5.9 s; 2 whole periods end at 9.2 s
]


def coarse_comparison(tmp_path_factory, solver, extra=()):
    from analysis.wave_tank import compare
    from solver.cli import main

    out = tmp_path_factory.mktemp(f"tank_{solver}") / "run.nc"
    argv = ["run", "wave_tank", "-o", str(out), "--no-progress", "--set", f"solver={solver}"]
    for item in COARSE + list(extra):
        argv += ["--set", item]
    assert main(argv) == 0
    return compare(out)


@pytest.fixture(scope="module")
def isph_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "isph")


@pytest.fixture(scope="module")
def wcsph_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph")


# WCSPH at the kernel support DualSPHysics uses (h = 1.2 sqrt(2) dx) with laminar viscosity: the
# study's wcsph_wendland, which keeps the plain pressure gradient (the scene default before
# 2026-12-23, with which its numbers below were measured)
WENDLAND = ["kernel=wendland_c2", "resolution.h_over_dx=1.7", "fluid.viscosity=laminar"]
PLAIN_GRADIENT = ["wcsph.gradient_correction=false"]


@pytest.fixture(scope="module")
def wcsph_wendland_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph", WENDLAND + PLAIN_GRADIENT)


def first_harmonic_elevation(table):
    row = table[(table.quantity == "elevation") & (table.harmonic == 1)].iloc[0]
    assert row.status == "ok" and np.isfinite(row.amplitude), row.note
    return row


def assert_wave_at_the_first_gauge(table, *, height, phase_deg, u, u_phase_deg):
    """First-harmonic height and phase at the coarse tank's gauge, and u at its three probe
    depths, within the given relative and degree bounds."""
    row = first_harmonic_elevation(table)
    assert abs(row.amplitude_error) < height, row.amplitude_error
    assert abs(row.phase_error_deg) < phase_deg, row.phase_error_deg
    rows = table[table.quantity == "u"]
    assert len(rows) == 3
    assert (rows.amplitude_error.abs() < u).all(), rows.amplitude_error.tolist()
    assert (rows.phase_error_deg.abs() < u_phase_deg).all(), rows.phase_error_deg.tolist()


def test_isph_first_harmonic_height_within_10_percent(isph_tank):
    """Issue #4: first-harmonic height at the first gauge within 10% of linear theory on a coarse
    tank (d/dx = 10). Measured: +3.41% at x = L/2, phase -2.5 degrees (before the tank was
    lengthened for the damping layer's reflection: +3.5%, -1.7; +4.7%, +2.4 with
    isph.consistent_operators false); at d/dx = 10 the wave spans
    1.3 particle spacings, so 10% is the resolution's, not the solver's, limit."""
    row = first_harmonic_elevation(isph_tank)
    assert abs(row.amplitude_error) < 0.10, row.amplitude_error
    assert abs(row.phase_error_deg) < 15.0, row.phase_error_deg


def test_isph_velocity_under_the_gauge_follows_theory(isph_tank):
    """Horizontal velocity amplitude at three depths under the gauge within 10% (measured +0.5%
    to +1.2%) and in phase within 10 degrees (measured -3.5 to -3.8)."""
    rows = isph_tank[isph_tank.quantity == "u"]
    assert len(rows) == 3
    assert (rows.amplitude_error.abs() < 0.10).all(), rows.amplitude_error.tolist()
    assert (rows.phase_error_deg.abs() < 10.0).all(), rows.phase_error_deg.tolist()


def test_wcsph_first_harmonic_height_within_10_percent(wcsph_tank):
    """Issue #4's coarse 10% with WCSPH's scene defaults (quartic at h = 1.3 dx, DBC walls,
    artificial viscosity, the pressure term's gradient correction): measured -8.80% at x = L/2,
    +8.6 degrees. The phase bound is ISPH's on this tank, 15 degrees."""
    row = first_harmonic_elevation(wcsph_tank)
    assert abs(row.amplitude_error) < 0.10, row.amplitude_error
    assert abs(row.phase_error_deg) < 15.0, row.phase_error_deg


@pytest.fixture(scope="module")
def wcsph_plain_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph", PLAIN_GRADIENT)


def test_gradient_correction_recovers_most_of_the_default_kernels_wave(wcsph_plain_tank, wcsph_tank):
    """The quartic at h = 1.3 dx with the kernel gradient correction of the pressure term (the
    default; the lattice's shear stiffness removed, test_lattice_elasticity): measured -8.80% at
    x = L/2, +8.6 degrees, against -23.1%, +11.1 with the plain gradient. At least half the
    deficit recovered (the correction measurably doing its job, not the bound's slack), and the
    plain run still makes a wave of the paddle's frequency within 40% and 30 degrees of theory
    (a broken paddle or gauge fails that)."""
    plain = first_harmonic_elevation(wcsph_plain_tank)
    corrected = first_harmonic_elevation(wcsph_tank)
    assert abs(plain.amplitude_error) < 0.40, plain.amplitude_error
    assert abs(plain.phase_error_deg) < 30.0, plain.phase_error_deg
    assert abs(corrected.amplitude_error) < 0.10, corrected.amplitude_error
    assert abs(corrected.amplitude_error) < 0.5 * abs(plain.amplitude_error), (plain.amplitude_error, corrected.amplitude_error)
    assert abs(corrected.phase_error_deg) < 15.0, corrected.phase_error_deg


def test_wcsph_wendland_first_harmonic_height_within_10_percent(wcsph_wendland_tank):
    """Issue #4's 10% for WCSPH, with Wendland C2 at h = 1.7 dx (36 neighbours instead of 21) and
    laminar viscosity: measured -4.81% at x = L/2, phase +8.5 degrees (artificial viscosity:
    -6.68%, +7.9). The wider support softens the particle lattice's shear elasticity, which with
    h = 1.3 dx takes a quarter of the wave height."""
    row = first_harmonic_elevation(wcsph_wendland_tank)
    assert abs(row.amplitude_error) < 0.10, row.amplitude_error
    assert abs(row.phase_error_deg) < 15.0, row.phase_error_deg


@pytest.fixture(scope="module")
def wcsph_wendland_artificial_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph", [item for item in WENDLAND if not item.startswith("fluid.viscosity")] + PLAIN_GRADIENT)


def test_artificial_viscosity_costs_at_most_its_viscous_decay(wcsph_wendland_tank, wcsph_wendland_artificial_tank):
    """Artificial viscosity alpha = 0.01 acts at most as nu = alpha h c0 / 8 (Monaghan's 2D
    equivalence; the term acts only on approaching pairs, so less), and a linear wave's amplitude
    decays as exp(-2 nu k^2 x / cg) (Lamb, laminar nu = 1e-6 negligible): at the gauge, x = L/2,
    that bounds the height laminar viscosity keeps over artificial (here 2.0 points). Measured:
    -4.81% against -6.68%, 1.87 points; the lower bound (a fifth of the estimate) fails if the
    artificial term stops damping."""
    import math

    from solver.wave_theory import G, group_velocity

    depth, kd, dx = 0.5, 1.0, 0.05
    k = kd / depth
    omega = math.sqrt(G * k * math.tanh(kd))
    nu = 0.01 * 1.7 * dx * 10.0 * math.sqrt(G * depth) / 8.0
    estimate = 1.0 - math.exp(-2.0 * nu * k * k * (math.pi / k) / float(group_velocity(omega, depth)))
    kept = first_harmonic_elevation(wcsph_wendland_tank).amplitude_error - first_harmonic_elevation(wcsph_wendland_artificial_tank).amplitude_error
    assert 0.2 * estimate < kept < 1.1 * estimate, (kept, estimate)


# The study's wcsph_wendland wave tank: wall and paddle dummies take the pressure extrapolated from
# the fluid (Adami et al. 2012) instead of DBC's own continuity equation
EXTRAPOLATED_WALLS = ["wcsph.boundary=extrapolated"]


@pytest.fixture(scope="module")
def wcsph_wendland_extrapolated_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph", WENDLAND + EXTRAPOLATED_WALLS + PLAIN_GRADIENT)


def test_wcsph_with_extrapolated_walls_meets_issue_4_at_the_first_gauge(wcsph_wendland_extrapolated_tank):
    """Issue #4's 3% and 10 degrees, already at d/dx = 10, at x = L/2: what is left of WCSPH's
    deficit at the paddle once the paddle's dummies stop being DBC walls. Measured: -0.12%, +2.5
    degrees; u at three depths -2.5%, +1.7%, -3.9% (the 5% of the issue's profile target), within
    3.7 degrees. In the tank this test used before, whose damping layer began one wavelength past
    the gauge, the layer's reflection was inside the window: -2.09%, +3.0 degrees."""
    assert_wave_at_the_first_gauge(wcsph_wendland_extrapolated_tank, height=0.03, phase_deg=10.0, u=0.05, u_phase_deg=10.0)


# the study's wcsph_corrected: the gradient correction faded in from det M = 0.5 to 0.8
STUDY_CORRECTION = ["wcsph.gradient_correction=true", "wcsph.correction_min_determinant=0.5", "wcsph.correction_blend_width=0.3"]


@pytest.fixture(scope="module")
def wcsph_study_corrected_tank(tmp_path_factory):
    return coarse_comparison(tmp_path_factory, "wcsph", WENDLAND + EXTRAPOLATED_WALLS + STUDY_CORRECTION)


def test_the_studys_corrected_wcsph_makes_the_linear_wave_at_the_first_gauge(wcsph_study_corrected_tank):
    """The study's wcsph_corrected method (Wendland C2 1.7 dx, laminar, extrapolated walls, the
    pressure term's gradient correction blended in over det M = 0.5 to 0.8), the only place where
    these run together in the tank. Measured: -0.47% at x = L/2, +3.0 degrees; u at three depths
    -0.2%, -2.1%, -5.4%, within 3.5 degrees (with the correction switched on at det M = 0.6
    instead: +2.58%, -0.5 degrees, u within 4.7%). The bounds are 5% for the height (the wave is
    1.3 dx high here; what the correction buys, less decay, shows only farther down the tank,
    README) and the velocity tests' 10% and 10 degrees."""
    assert_wave_at_the_first_gauge(wcsph_study_corrected_tank, height=0.05, phase_deg=10.0, u=0.10, u_phase_deg=10.0)


def test_the_blended_correction_adds_no_surface_noise(wcsph_wendland_extrapolated_tank, wcsph_study_corrected_tank):
    """The gauge's fit residual (mean and three harmonics removed), relative to the first harmonic:
    measured 2.25% with the correction blended in over det M = 0.5 to 0.8 against 2.28% plain; the
    correction switched on at det M = 0.6 instead left 17.8% (non-harmonic noise near 2.5 times the
    wave frequency, README "Blending the correction in"). The bound, twice the plain run's, passes
    the blend's run-to-run spread in the finer tanks (1-2 times plain) and fails the step."""
    def noise(table):
        row = first_harmonic_elevation(table)
        return row.residual_rms / row.amplitude

    assert noise(wcsph_study_corrected_tank) < 2.0 * noise(wcsph_wendland_extrapolated_tank), (noise(wcsph_study_corrected_tank), noise(wcsph_wendland_extrapolated_tank))


def test_dbc_walls_cost_wave_height_and_lead_in_phase(wcsph_wendland_tank, wcsph_wendland_extrapolated_tank):
    """The same tank with DBC walls makes less wave and runs ahead: -4.81% against -0.12% and
    +8.5 against +2.5 degrees, 4.7 points and 6.0 degrees. A DBC wall's fluid keeps about a
    spacing off its dummies (the DBC gap), so the paddle acts as if its face stood closer to the
    gauge: k dx = 5.7 degrees of lead per spacing here. The bounds ask for the sign of each effect
    and half its measured size."""
    dbc = first_harmonic_elevation(wcsph_wendland_tank)
    extrapolated = first_harmonic_elevation(wcsph_wendland_extrapolated_tank)
    assert extrapolated.amplitude_error - dbc.amplitude_error > 0.023, (dbc.amplitude_error, extrapolated.amplitude_error)
    assert dbc.phase_error_deg - extrapolated.phase_error_deg > 3.0, (dbc.phase_error_deg, extrapolated.phase_error_deg)


def test_wcsph_wendland_velocity_under_the_gauge_follows_theory(wcsph_wendland_tank):
    """u at three depths within 10% (measured -3.5% to -7.3%) and within 15 degrees (measured
    +7.4 to +9.1: the gauge's own phase lag, +8.5, carried down the column)."""
    rows = wcsph_wendland_tank[wcsph_wendland_tank.quantity == "u"]
    assert len(rows) == 3
    assert (rows.amplitude_error.abs() < 0.10).all(), rows.amplitude_error.tolist()
    assert (rows.phase_error_deg.abs() < 15.0).all(), rows.phase_error_deg.tolist()


def test_steps_before_a_sample_are_never_slivers():
    """solver.integrators.step_to: no step shorter than dt / 2 on the way to a sample time (an
    ISPH sliver step made the projection pressure spike; see its docstring), and the sample time is hit."""
    from solver.integrators import step_to

    dt = 1.0
    for remaining in (0.3, 1.0, 1.0001, 1.5, 1.9999, 2.0, 2.0001, 7.3):
        t, steps = 0.0, []
        while remaining - t > 1e-12:
            steps.append(step_to(dt, t, remaining))
            t += steps[-1]
        assert t == pytest.approx(remaining, abs=1e-12)
        assert min(steps) >= min(0.5 * dt, remaining) - 1e-12
        assert max(steps) <= dt


# --- a free wave packet: does the wave keep its energy once it has left the paddle? ------------

PACKET = [
    # kd = 2.5 at d/dx = 10: three periods of paddle motion (one of ramp up, one of ramp down);
    # the packet is free from t = 4T = 3.6 s until its front reaches the damping layer at 6 s
    "resolution.dx=0.05", "wave.kd=2.5", "wave.ramp_periods=1", "wave.stop_periods=3",
    "tank.length=5.8", "stations.gauges_wavelengths=[0.5,1.0]", "stations.profile_wavelengths=null",
    "time.end=6.0",
]


def packet_energy_growth_per_period(tmp_path_factory, solver, cfl, extra=()):
    """Relative change per period of the fluid's kinetic energy, averaged over whole periods,
    from the end of the paddle's ramp down to the end of the run. For a linear wave packet the
    kinetic energy is half the wave energy, which nothing in inviscid theory changes."""
    import xarray as xr
    from solver.cli import main

    out = tmp_path_factory.mktemp(f"packet_{solver}_{cfl}") / "run.nc"
    argv = ["run", "wave_tank", "-o", str(out), "--no-progress", "--set", f"solver={solver}", "--set", f"time.cfl={cfl}"]
    for item in PACKET + list(extra):
        argv += ["--set", item]
    assert main(argv) == 0
    ds = xr.load_dataset(out)
    t, energy = ds.time.values, ds.kinetic_energy.values
    period = 2 * math.pi / float(ds.wave_omega)
    free_from = float(ds.paddle_stop_time) + float(ds.paddle_ramp_duration)
    starts = np.arange(free_from, t[-1] - period + 1e-9, period / 2)
    means = [energy[(t >= a) & (t < a + period)].mean() for a in starts]
    return (means[-1] / means[0]) ** (1.0 / (starts[-1] - starts[0]) * period) - 1.0


@pytest.fixture(scope="module")
def isph_packet_growth(tmp_path_factory):
    return {cfl: packet_energy_growth_per_period(tmp_path_factory, "isph", cfl) for cfl in (0.2, 0.05)}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="ISPH's waves gain energy as they travel: +6.4% per period at the default CFL 0.2, +3.1% at 0.05 (+15.7%, +9.2% with isph.consistent_operators false; issue #4, README)")
def test_isph_wave_packet_keeps_its_energy(isph_packet_growth):
    """Inviscid linear theory: 0. Tolerance 1.5% per period, what issue #4's 3% height target
    over the two wavelengths to its farthest gauge allows (a deep-water wave takes two periods to
    travel a wavelength at the group velocity, and energy goes as the height squared)."""
    growth = isph_packet_growth[0.2]
    print(f"ISPH packet, kd = 2.5, d/dx = 10: kinetic energy {100 * growth:+.2f}% per period at CFL 0.2, {100 * isph_packet_growth[0.05]:+.2f}% at 0.05")
    assert abs(growth) < 0.015


def test_consistent_operators_remove_most_of_the_packet_gain(tmp_path_factory, isph_packet_growth):
    """Inviscid theory: no gain. The plain divergence sees only the fluid side of the support the
    surface cuts (test_isph), and the projection leaves that divergence in the surface rows: with
    the plain operators the packet gains +15.7% per period, with the consistent ones +6.4%. The
    bound, half the plain gain, fails if the divergence stops mattering."""
    plain = packet_energy_growth_per_period(tmp_path_factory, "isph", 0.2, ["isph.consistent_operators=false"])
    assert 0.0 < isph_packet_growth[0.2] < 0.5 * plain, (isph_packet_growth[0.2], plain)


def test_isph_wave_packet_energy_gain_falls_with_the_time_step(isph_packet_growth):
    """The gain is a time-integration error: a quarter of the Courant number (2.5 times as many
    steps here, 1500 against 600: the probe clock already shortens the steps at 0.2) takes half
    of it away. Measured: +6.4% and +3.1% per period (+15.7%, +9.2% with the plain operators); the
    bound 0.7 fails if the gain stops depending on the step."""
    assert 0.0 < isph_packet_growth[0.05] < 0.7 * isph_packet_growth[0.2]


def test_a_paddle_without_a_ramp_starts_at_full_speed(tmp_path):
    """With ``wave.ramp_periods: 0`` the path's velocity at t = 0 is (S/2) omega; the paddle's
    particles must carry it from the first evaluation on (the t = 0 snapshot), and with a ramp
    they start at rest where they were built."""
    import xarray as xr

    from solver import cli

    for ramp in (0.0, 2.0):
        settings = ["resolution.dx=0.05", "stations.gauges_wavelengths=[0.5]", f"wave.ramp_periods={ramp}", "time.end=0.01", "output.snapshot_interval=1.0"]
        scene = build_scene(load_config("wave_tank", settings))
        out = tmp_path / f"ramp{ramp}.nc"
        assert cli.main(["run", "wave_tank", "-o", str(out), "--threads", "1", "--no-progress", *sum((["--set", s] for s in settings), [])]) == 0
        paddle = scene.particles.in_creation_order(scene.particles.group) == PADDLE_GROUP
        with xr.open_dataset(out) as ds:
            u0 = ds["particle_u"].values[0]
            x0 = ds["particle_x"].values[0]
        expected = scene.motions[0].path.velocity(0.0)[0]
        assert (expected > 0.0) == (ramp == 0.0)
        np.testing.assert_allclose(u0[paddle], expected, rtol=1e-6)
        np.testing.assert_array_equal(x0, scene.particles.in_creation_order(scene.particles.x).astype(np.float32))
