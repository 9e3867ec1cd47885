# @package _global_
# §3.5.1 Experiment 2 (Fig. 3.9-3.13): X_d = [sin t + sin 2t, cos t + 2 cos 2t], gains of exp 1
experiment: {chapter: 3, number: 2, figures: "3.9-3.13"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 2.0], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [2.5, 3.5]]   # x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [2.5, 3.5]
iterations: 15          # "fifteen iterations"
