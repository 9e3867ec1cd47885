# @package _global_
# §4.5.1 Experiment 2 (Fig. 4.9-4.14): X_d = [sin t + sin 0.5t, cos t + 0.5 cos 0.5t], ten iterations on [0, 8π]
experiment: {chapter: 4, number: 2, figures: "4.9-4.14"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [1.0, 2.0]]   # x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [1, 2]
iterations: 10          # "ten times"
T: 25.132               # t ∈ [0, 8π]; 8π = 25.13274 rounded down to 25.132 so that dt = 1e-3 divides T
q1: 1.0                 # q1 = 1
q2: 0.03                # q2 = 0.03
gamma: 0.5              # γ = 0.5
lam: 2.0                # λ = 2
K: 2.0                  # K = 2
k1: 3.0                 # k1 = 3
nn:
  phi:
    neurons: 10         # l = 10
    centres: [2.0, 3.0, 2.0, 3.0, 2.0]   # μ_j = (1/l)(2j − l)[2, 3, 2, 3, 2]
