# @package hydra
# Run and sweep folders under outputs/ (relative to where `ailc` is started).
run:
  dir: outputs/runs/${now:%Y-%m-%d_%H-%M-%S-%f}_${hydra.job.config_name}
sweep:
  dir: outputs/sweeps/${now:%Y-%m-%d_%H-%M-%S-%f}_${hydra.job.config_name}
  subdir: ${hydra.job.num}
job:
  chdir: false
callbacks:
  sweep_summary:
    _target_: ailc_cli.app.SweepSummary
