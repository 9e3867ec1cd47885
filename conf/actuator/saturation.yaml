# Input saturation (5.3): u = v for |v| < u_M, u_M sgn(v) otherwise. The bound is the
# top-level key `u_M` (set per experiment), so that `ailc run chapter5 u_M=2` works.
module: ailc_cli.components.actuators.saturation   # the module of its equations
