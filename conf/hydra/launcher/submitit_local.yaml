# hydra-submitit-launcher's submitit_local, run by ailc's launcher class: its keys, and
# jobs_per_task (0: one task per CPU) — hydra_plugins/ailc_launcher/ailc_submitit.py
defaults:
  - _self_
  - ailc_submitit_local
