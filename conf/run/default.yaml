# @package _global_
# The run keys every experiment shares, at the top level like the book's symbols
# (`ailc run chapter3 seed=3 solver=trbdf2`); an experiment's own YAML overrides any of them
# (chapter 5's tolerances, chapter 6's x0), as do its exp/N.yaml files.
seed: 0                 # not given in the book: seed of the initial-state and noise generators
dt: 1.0e-3              # not given in the book: the grid that traces and metrics are written on, and the rk4 step (docs/convergence.md; docs/chapter5.md, docs/chapter6.md: results at 5e-4 agree)
solver: rk4             # not given in the book: rk4 (classical RK4, fixed step dt) or trbdf2 (L-stable TR-BDF2, error-controlled, steps end on the grid; docs/decisions.md)
rtol: 1.0e-10           # not given in the book: trbdf2's relative local error tolerance (docs/convergence.md: 1e-10 completes the book; 1e-9 lets chapter 2's slide along the floored layer break at some random initial states)
atol: 1.0e-13           # not given in the book: trbdf2's absolute local error tolerance
x0: null                # null: drawn per iteration from x0_interval (seeded); a list (one value per state): fixed
diverge_bound: 1.0e8    # not given in the book: |state| or |signal| above this stops the run
save: full              # not given in the book: what a run stores: full (traces.h5 with the traces below) or metrics (summary tables only, no traces.h5)
save_every: 1           # not given in the book: keep every Nth grid point of a saved iteration (and always its last)
save_signals: null      # not given in the book: null = every state and signal; else a list of names to keep (t is always kept)
save_iterations: null   # not given in the book: null = every iteration; else a list of k (-1: the last iteration run)
