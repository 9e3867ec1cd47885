# @package hydra
# Run and sweep folders under outputs/ (relative to where `ailc` is started).
defaults:
  - override launcher: ailc   # sweeps in parallel, one forked worker per job (hydra_plugins/)
  - override sweeper: ailc    # the basic sweeper's jobs; skips a resumed sweep's complete jobs
run:
  dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S-%f}_${hydra.job.config_name}
sweep:
  dir: outputs/sweeps/${now:%Y-%m-%d_%H-%M-%S-%f}_${hydra.job.config_name}
  subdir: ${hydra.job.num}
job:
  chdir: false
