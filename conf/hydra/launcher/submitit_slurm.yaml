# hydra-submitit-launcher's submitit_slurm, run by ailc's launcher class: its keys, and
# jobs_per_task (0: array_parallelism tasks) — hydra_plugins/ailc_launcher/ailc_submitit.py
defaults:
  - _self_
  - ailc_submitit_slurm
