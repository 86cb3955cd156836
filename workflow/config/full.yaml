# Full-resolution study of issue #4: d/dx = 40, H/L = 0.02, kd from 0.6 to 2.5 (cluster:
# snakemake --profile workflow/profiles/slurm --configfile workflow/config/full.yaml).
solvers: [wcsph, isph]

wave_tank:
  methods:  # name (labels the run files) -> solver, and kernel, h/dx, cfl, viscosity and (WCSPH) boundary, gradient_correction, correction_min_determinant, correction_blend_width, correction_refresh and split_depth where not the scene defaults
    isph: {solver: isph}
    # wcsph and wcsph_wendland (here and in the sway sections) keep the plain pressure gradient, the
    # scene default before 2026-12-23 and what every README number of theirs was measured with;
    # wcsph_corrected carries the correction (the scene default since)
    wcsph: {solver: wcsph, gradient_correction: false}
    # WCSPH at the support DualSPHysics uses (h = 1.2 sqrt(2) dx): its shear-elastic particle
    # lattice is far softer than at h = 1.3 dx (see README, "WCSPH and the kernel support"); with
    # laminar viscosity: artificial viscosity (alpha = 0.01) took 1.5 to 4 points of the height per
    # wavelength (README, "Artificial viscosity"); with the wall dummies' pressure extrapolated from
    # the fluid (Adami et al. 2012) instead of DBC's: up to kd = 1.6 DBC's paddle made 0.9-5.6
    # points less wave by L/2, and at every kd a 1.4-11.8 deg phase lead at L (README, "WCSPH's wall model")
    wcsph_wendland: {solver: wcsph, kernel: wendland_c2, h_over_dx: 1.7, viscosity: laminar, boundary: extrapolated, gradient_correction: false}
    # the same with the kernel gradient correction of the pressure term: the plain pressure gradient
    # of the lattice is short by 1 - M (0.6% for Wendland), and its height decay per wavelength at
    # d/dx = 20, kd = 1.3 was 4.02 +- 0.55%, corrected 2.49 +- 0.60%. The correction fades in from
    # det M = 0.5 to 0.8, so the free-surface row keeps the plain gradient: switched on at det M =
    # 0.6 instead, it left 5-20% of the wave amplitude as surface noise at the gauges, against 1.5-4.5%
    # blended (README, "WCSPH's kernel gradient correction" and "Blending the correction in")
    # The hydrostatic split's reference fades in over 4h, not the scene default 2h: at 2h the
    # fade-in ends at the velocity column's top point (one support under the trough), whose u was
    # 8.5% (kd = 1.6) and 5.5% (kd = 2.0) low; at 4h the d/dx = 40 tanks at kd = 1.6, 2.0 and 2.5
    # meet every issue #4 target, and the standing wave's period error is -0.20% against -1.88%.
    # Not the scene default: the plain quartic's lattice gets stiffer (README, "At d/dx = 20, kd = 1.6")
    # It rebuilds the correction's matrices at every evaluation (correction_refresh 0), as every README
    # number of it was measured; the scene default keeps them until a particle has moved 0.01 h
    wcsph_corrected: {solver: wcsph, kernel: wendland_c2, h_over_dx: 1.7, viscosity: laminar, boundary: extrapolated, gradient_correction: true, correction_min_determinant: 0.5, correction_blend_width: 0.3, correction_refresh: 0.0, split_depth: 4.0}
  kd: [0.6, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5]  # the frequency grid, as relative depth
  depth_over_dx: [40]  # resolutions of the grid
  convergence:  # extra runs at one kd for error against run time
    kd: 1.0
    depth_over_dx: [10, 20, 40, 80]
  depth: 0.5  # m
  steepness: 0.02  # H/L
  # At kd = 0.6, H/L = 0.02 is not a linear wave: Ursell number H L^2/d^3 = 23, the second
  # harmonic reaches 46% of the first, and the first harmonic trades energy with the free second
  # harmonic along the tank (ISPH, d/dx = 40: -7.1% at L). H/L = 0.005 (Ursell 5.7) is the
  # issue's linear comparison (README, "kd = 0.6 and the Ursell number")
  steepness_by_kd: {0.6: 0.005}
  height_over_depth: 1.6  # paddle and end-wall height
  ramp_periods: 2
  window_periods: 3  # whole steady periods at the farthest gauge
  gauges_wavelengths: [0.5, 1.0, 1.5, 2.0]
  profile_wavelengths: 1.0
  profile_points: 8

sway:  # forced sway of a floating rectangle B/T = 2 at h/T = 5 (the radiation problem)
  methods:
    # ISPH's sway force (surface pressure, T/dx = 5) at the default CFL 0.2: +4.2% / +8.0 deg against
    # potential flow; at 0.1: +4.3% / +5.5 deg (README, "Two estimates of the body force")
    isph: {solver: isph, cfl: 0.1}
    wcsph: {solver: wcsph, gradient_correction: false}
    wcsph_wendland: {solver: wcsph, kernel: wendland_c2, h_over_dx: 1.7, gradient_correction: false}
  omega_prime: [0.3, 0.5, 0.7, 0.9, 1.0, 1.1, 1.3, 1.5, 1.8]  # omega sqrt(B / (2 g)), Vugts' frequency
  amplitude_over_draft: [0.1]  # sway amplitude a/T of the frequency grid
  amplitude_sweep:  # extra amplitudes at one frequency: how linear the force is
    omega_prime: 1.0
    amplitude_over_draft: [0.05, 0.2, 0.4]
  draft_over_dx: [10, 20]
  beam: 0.2  # m
  draft: 0.1  # m
  depth: 0.5  # m
  freeboard_over_draft: 1.0
  ramp_periods: 2
  window_periods: 4  # whole steady periods of the force fit
  # ISPH's body force is sensitive to round-off away from omega' = 1 (one of four seeds moved the
  # semicircle's force phase by 30 deg at omega' = 0.9): each ISPH grid point runs again with
  # these isph.amg_seed, and results/tables/<case>_ensemble.csv gives the members' spread
  ensemble:
    methods: [isph]
    seeds: [1, 2, 3]

semicircle_sway:  # Vugts' (1968) semicircle, R = B/2 = T, in forced sway: against his experiments and potential flow
  shape: semicircle
  methods:
    # at R/dx = 10, next to the moving staircase, the wall rows' odd-even pressure mode grew at the
    # default wall stabilisation 0.05 and failed the run in 4 of 6 realisations tried; at 0.5 three
    # seeds completed, their radiated wave 5-6 points lower (README, "Vugts' semicircle")
    isph: {solver: isph, cfl: 0.1, wall_stabilisation: 0.5}
    wcsph: {solver: wcsph, gradient_correction: false}
    wcsph_wendland: {solver: wcsph, kernel: wendland_c2, h_over_dx: 1.7, gradient_correction: false}
  omega_prime: [0.4, 0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.35]  # inside the experiments' range (a22' to 1.36, b22' to 1.49)
  amplitude_over_draft: [0.1]
  amplitude_sweep:
    omega_prime: 1.0
    amplitude_over_draft: [0.05, 0.2]
  draft_over_dx: [10, 20]
  beam: 0.2  # m
  draft: 0.1  # m (= R)
  depth: 0.5  # m
  freeboard_over_draft: 1.0
  ramp_periods: 2
  window_periods: 4
  # ISPH's body force is sensitive to round-off away from omega' = 1 (one of four seeds moved the
  # semicircle's force phase by 30 deg at omega' = 0.9): each ISPH grid point runs again with
  # these isph.amg_seed, and results/tables/<case>_ensemble.csv gives the members' spread
  ensemble:
    methods: [isph]
    seeds: [1, 2, 3]

stability:  # stiff and extreme cases: each sweeps one scene key away from the scene's defaults, with each solver
  # listed. The table (results/tables/stability.csv) says whether each run completed or which health
  # check stopped it and when, and how near it came: WCSPH's largest density deviation, ISPH's
  # most pressure-solve iterations, the kinetic energy against the energy the scene can release
  # (dam break) or the work the swaying section did on the fluid
  cases:
    time_step:  # the dam break through its impact on the far wall (t sqrt(2g/a) = 8.9) at growing Courant numbers
      scene: dam_break  # walls 2 m high: ISPH's run-up jet flies ballistically to 1.6 m and would overtop the default 1 m
      solvers: [wcsph, isph]
      set: {time.end: 1.0, box.height: 2.0}
      sweep: {time.cfl: [0.2, 0.5, 1.0]}
    sound_speed:  # WCSPH's stiffness: the time step falls as 1/c0; a soft c0 compresses the water
      scene: dam_break
      solvers: [wcsph]
      set: {time.end: 1.0}
      sweep: {wcsph.sound_speed_factor: [5, 10, 20, 40]}
    steep_wave:  # kd = 1 at d/dx = 10, up to 0.93 of the breaking limit H/L = 0.142 tanh(kd) = 0.108
      scene: wave_tank  # walls 1 m high: H = 0.31 m at H/L = 0.1
      solvers: [wcsph, isph]
      set: {resolution.dx: 0.05, time.end: 10.0, tank.height: 1.0}
      sweep: {wave.steepness: [0.02, 0.06, 0.1]}
    sway_amplitude:  # the rectangle at omega' = 1, T/dx = 5, sway amplitude a/T = 0.1 and 0.5
      scene: sway_section  # freeboard 1.6 T: the run-up at a/T = 0.5 needs more than 2 a + 2 dx = 1.4 T
      solvers: [wcsph, isph]
      set: {resolution.dx: 0.02, section.freeboard: 0.16}
      sweep: {motion.amplitude: [0.01, 0.05]}
    sway_no_tension:  # the same with ISPH's fluid pressure floored at 0: without it the water under the section tore open at -10 kPa and the large sway blew up
      scene: sway_section
      solvers: [isph]
      set: {resolution.dx: 0.02, section.freeboard: 0.16, isph.pressure_floor: 0.0}
      sweep: {motion.amplitude: [0.01, 0.05]}
