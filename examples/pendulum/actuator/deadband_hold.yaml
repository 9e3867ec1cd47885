# A deadband hold in front of the plant (deadband_hold.py): u holds until |v − u| ≥ delta.
module: deadband_hold   # the import path of the module (this folder, joined with user=.)
delta: 0.05             # the threshold δ: changes of the command below it do not reach the plant
u0: 0.0                 # u_k(0), every iteration
