# The manipulator's state observer (6.8)/(6.29) of §6.3: x̂1' = K1 z1 + x̂2, x̂2' = K2 z1 + f̂ + Ĝu − u_r;
# K0 = [K1; K2] and the P of the drivers of (6.42)-(6.43) from the LMI (6.10), Q, λ, m1, D2 its data (§6.5).
module: ailc_cli.components.observers.manipulator   # the module of its form and gains
gain: book              # book: the printed K1 = diag(3.2821, 3.2824), K2 = diag(2.9695, 2.9698), P (§6.5); lmi: solve (6.10)
Q: [0.001, 0.002, 0.003, 0.004]   # §6.5: Q = diag{0.001, 0.002, 0.003, 0.004}
lam: null               # null: λ of (6.7) is a variable of the LMI; a number fixes it
m1: null                # not given in the book: m1 of (6.2) in (6.10); null = the manipulator's bound (ailc_cli/components/manipulator.py: inertia_bounds)
D2: 0.0                 # not given in the book: D2 of (6.7), the bound of the control signal (as `ailc lmi chapter6`)
