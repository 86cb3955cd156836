# Cluster profile for the full study: snakemake --profile workflow/profiles/slurm --configfile workflow/config/full.yaml
# Needs the SLURM executor plugin on the cluster's login node: pip install snakemake-executor-plugin-slurm
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
default-resources:
  runtime: 120  # minutes
  mem_mb: 4000
  slurm_partition: ""  # set to your partition, or leave empty for the cluster's default
set-resources:
  run_wave_tank:
    runtime: 2880  # d/dx = 80 ISPH runs take longer than a day on one core
    mem_mb: 16000
