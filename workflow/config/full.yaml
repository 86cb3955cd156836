# Full-resolution study of issue #4: d/dx = 40, H/L = 0.02, kd from 0.6 to 2.5 (cluster:
# snakemake --profile workflow/profiles/slurm --configfile workflow/config/full.yaml).
solvers: [wcsph, isph]

wave_tank:
  kd: [0.6, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5]  # the frequency grid, as relative depth
  depth_over_dx: [40]  # resolutions of the grid
  convergence:  # extra runs at one kd for error against run time
    kd: 1.0
    depth_over_dx: [10, 20, 40, 80]
  depth: 0.5  # m
  steepness: 0.02  # H/L
  height_over_depth: 1.6  # paddle and end-wall height
  ramp_periods: 2
  window_periods: 3  # whole steady periods at the farthest gauge
  gauges_wavelengths: [0.5, 1.0, 1.5, 2.0]
  profile_wavelengths: 1.0
  profile_points: 8
