# @package _global_
# §2.5.1 Experiment 2 (Fig. 2.9-2.13): X_d = [sin t + sin 1.5t, cos t + 1.5 cos 1.5t]
experiment: {chapter: 2, number: 2, figures: "2.9-2.13"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 1.5], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [2.0, 3.0]]   # x1(0) ∈ [−0.5, 0.5], x2(0) ∈ [2, 3]
