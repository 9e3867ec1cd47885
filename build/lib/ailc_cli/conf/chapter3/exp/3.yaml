# @package _global_
# §3.5.1 Experiment 3 (Fig. 3.14): exp 2 with larger gains; converges faster than exp 2 (Fig. 3.13)
experiment: {chapter: 3, number: 3, figures: "3.14"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 2.0], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [2.5, 3.5]]
iterations: 15          # not given in the book for exp 3: as exp 2, so Fig. 3.13 and 3.14 compare
lam: 3.0                # λ = 3
K: 4.0                  # K = 4
gamma: 0.5              # γ = 0.5
q1: 2.0                 # q1 = q2 = 2
q2: 2.0
q3: 0.02                # q3 = 0.02
                        # ε = λ ε1 + ε2 = 4, as the book states (epsilon: null)
