# @package _global_
# §4.5.1 Experiment 3 (Fig. 4.15): exp 2 with larger gains; ∫s² only slightly lower than exp 2 (Fig. 4.14)
experiment: {chapter: 4, number: 3, figures: "4.15"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [1.0, 2.0]]
iterations: 10          # not given in the book for exp 3: as exp 2, so Fig. 4.14 and 4.15 compare
T: 25.132               # [0, 8π], as exp 2
k1: 3.0                 # as exp 2 ("remaining other parameters unchanged")
lam: 3.0                # λ = 3
K: 4.0                  # K = 4
gamma: 0.5              # γ = 0.5
q1: 2.0                 # q1 = q2 = 2
q2: 2.0                 # book misprint: the print adds q3 = 0.02, which has no place in (4.31)-(4.32); ignored
                        # ε = λ ε1 + ε2 = 4, as the book states (epsilon: null)
nn:
  phi:
    neurons: 10         # as exp 2
    centres: [2.0, 3.0, 2.0, 3.0, 2.0]
